"""Render the console for the README: ``docs/figures/console.png``.

    .venv/bin/python tools/console_screenshot.py [--out docs/figures/console.png]

Starts the service on a free loopback port, opens the console in Debian's Chromium (Playwright)
with a shared-URL query (plant:3:50, the paper's (10, 10) -> (490, 490), A* beside Theta*, the
trajectory coloured by speed), waits until the plans are drawn, and saves a screenshot.
"""

from __future__ import annotations

import argparse
import socket
import threading
import time
from pathlib import Path

import uvicorn
from playwright.sync_api import sync_playwright

from petropath.service import ServiceConfig, create_app

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--no-first-run"]  # fmt: skip
QUERY = "map=plant:3:50&start=10,10&goal=490,490&planner=astar&compare=theta_star&trajectory=1"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/figures/console.png")
    out = Path(ap.parse_args().out)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = uvicorn.Server(
        uvicorn.Config(create_app(ServiceConfig()), host="127.0.0.1", port=port, log_level="warning")
    )
    threading.Thread(target=server.run, daemon=True).start()
    while not server.started:
        time.sleep(0.05)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        page = browser.new_page(viewport={"width": 1680, "height": 900})
        page.goto(f"http://127.0.0.1:{port}/?{QUERY}")
        page.wait_for_selector("body[data-plan-status]", timeout=60_000)
        out.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(out))
        browser.close()
    server.should_exit = True
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
