"""`bnet view DIR`: a recorded run as one offline web page, DIR/view.html (`--serve` serves it
on localhost)."""

from __future__ import annotations

import argparse
import functools
import http.server
import sys
from pathlib import Path

from bnet.common.errors import BnetError


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "view",
        help="replay a recorded run in a web browser (writes DIR/view.html)",
        description="Write DIR/view.html from a run folder's run.mcap and trace: the world "
        "from above with the robot's path and the people, the camera frame with detections, "
        "the runtime's queue and BAC row, and the Fig. 8 timeline, with a slider and a play "
        "button. The page is one file and works offline. Exit codes: 0 done, 1 a folder "
        "that is not a recorded run, 2 usage.",
    )
    parser.add_argument("folder", type=Path, help="a run folder bnet run wrote")
    parser.add_argument(
        "--serve", action="store_true", help="serve the page on 127.0.0.1 until interrupted"
    )
    parser.add_argument(
        "--force", action="store_true", help="replace a view.html bnet view did not write"
    )
    parser.add_argument("--port", type=_port, default=0, help="port for --serve (0: any free one)")
    parser.set_defaults(handler=run)


def _port(text: str) -> int:
    if not text.isdigit() or int(text) > 65535:
        raise argparse.ArgumentTypeError(f"'{text}' is not a port (0-65535; 0 picks a free one)")
    return int(text)


def run(args: argparse.Namespace) -> int:
    from bnet.app.view.page import write_view

    written = write_view(args.folder, force=args.force)
    print(
        f"wrote {written.path} ({written.size / 1e6:.1f} MB, {written.frames} camera frames)",
        file=sys.stderr,
    )
    if args.serve:
        serve(written.path, args.port)
    return 0


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:
        pass


def serve(page: Path, port: int) -> None:
    """Serve the page's folder on 127.0.0.1 (a free port unless `port`), print its address,
    and stop cleanly on Ctrl-C (or SIGTERM turned into KeyboardInterrupt by the CLI)."""
    handler = functools.partial(_QuietHandler, directory=str(page.parent))
    try:
        server = http.server.ThreadingHTTPServer(("127.0.0.1", port), handler)
    except OSError as error:
        raise BnetError(
            f"cannot serve on 127.0.0.1:{port}: {error.strerror}",
            hint="leave out --port to get a free one",
        ) from None
    with server:
        bound = server.server_address[1]
        print(f"serving http://127.0.0.1:{bound}/{page.name} (Ctrl-C stops)", flush=True)
        try:
            server.serve_forever()
        except KeyboardInterrupt:
            print("stopped", file=sys.stderr)
