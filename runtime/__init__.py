"""Executes compiled programs: behavior primitives, fusion, behavior networks, task scheduling."""
