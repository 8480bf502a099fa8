"""One module per `bnet` subcommand; each exposes `register(subparsers)`."""
