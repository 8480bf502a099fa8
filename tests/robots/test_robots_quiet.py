"""Renderer processes print none of pybullet's chatter, yet their errors still show."""

from __future__ import annotations

import multiprocessing as mp
import os
from multiprocessing.connection import Connection

from robots_helpers import person, room

from bnet.common.quiet import descriptors_silenced, restore_stderr, send_stderr
from bnet.robots import DriveLimits
from bnet.robots.render import ProcessRenderer


def test_renderer_processes_print_nothing(capfd):
    capfd.readouterr()
    renderer = ProcessRenderer(room(people=(person(),)), DriveLimits(), workers=2)
    renderer.close()  # the workers connected their clients: "argv[0]=" would be out by now
    out, err = capfd.readouterr()
    assert "argv[0]" not in out
    assert "build time" not in err
    assert out == err == ""


def _child(conn: Connection) -> None:
    os.write(1, b"to stdout\n")
    os.write(2, b"before restore\n")
    restore_stderr(conn)
    os.write(2, b"after restore\n")


def test_a_child_gets_standard_error_back(capfd):
    capfd.readouterr()
    context = mp.get_context("spawn")
    conn, child = context.Pipe()
    with descriptors_silenced(1, 2):
        process = context.Process(target=_child, args=(child,))
        process.start()
    child.close()
    send_stderr(conn, process.pid)
    process.join(timeout=30)
    conn.close()
    out, err = capfd.readouterr()
    assert process.exitcode == 0
    assert out == ""
    assert err == "after restore\n"
