"""A run's tables, recognition rates and timeline, made from its folder."""
