#!/usr/bin/env python3
"""Prints the title of a page in headless Chromium after it has run for some real seconds.

    scripts/web-title.py URL SECONDS [UNTIL]

Chromium is driven over its DevTools protocol on a pipe (--remote-debugging-pipe: no network port,
no Python packages): the page runs in real time, frame by frame as a browser shows it (a virtual-time
budget gives a page that asks for a frame at every frame only a few frames), and its title is read
with Runtime.evaluate every half second until it matches the regular expression UNTIL (if given) or
SECONDS have passed. Lines the page wrote on its console go to stderr prefixed "CONSOLE"; the exit
status is 0 when the title was read (and matched), 1 otherwise, 2 on bad arguments.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import time


def to_fds_3_and_4(read_end, write_end):
    """In the child: the command pipe's read end on fd 3, the answer pipe's write end on fd 4, both
    inherited by the browser (a pipe's fds are not inherited by default, and dup2 onto itself keeps
    that)."""
    r, w = os.dup(read_end), os.dup(write_end)
    os.dup2(r, 3, inheritable=True)
    os.dup2(w, 4, inheritable=True)


def main():
    if len(sys.argv) not in (3, 4):
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    url, seconds = sys.argv[1], float(sys.argv[2])
    until = re.compile(sys.argv[3]) if len(sys.argv) == 4 else None
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if not browser:
        print("error: no chromium; install Debian's package: apt-get install chromium", file=sys.stderr)
        return 2
    to_chrome_r, to_chrome_w = os.pipe()
    from_chrome_r, from_chrome_w = os.pipe()
    # Chromium reads commands on fd 3 and writes answers on fd 4.
    proc = subprocess.Popen(
        [browser, "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--window-size=1400,900", "--remote-debugging-pipe",
         "about:blank"],
        preexec_fn=lambda: to_fds_3_and_4(to_chrome_r, from_chrome_w),
        close_fds=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(to_chrome_r)
    os.close(from_chrome_w)
    reader = os.fdopen(from_chrome_r, "rb")
    buf = b""
    ids = iter(range(1, 1 << 30))
    console = []

    def read_message():
        nonlocal buf
        while b"\0" not in buf:
            chunk = reader.read1(65536)
            if not chunk:
                raise RuntimeError("chromium closed the pipe")
            buf += chunk
        msg, buf = buf.split(b"\0", 1)
        return json.loads(msg)

    def call(method, params=None, session=None):
        n = next(ids)
        msg = {"id": n, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(to_chrome_w, json.dumps(msg).encode() + b"\0")
        while True:
            m = read_message()
            if m.get("method") == "Runtime.consoleAPICalled":
                args = m["params"].get("args", [])
                console.append(" ".join(str(a.get("value", a.get("description", ""))) for a in args))
            if m.get("id") == n:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})

    title = None
    try:
        target = call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        call("Runtime.enable", session=session)
        call("Page.enable", session=session)
        call("Page.navigate", {"url": url}, session=session)
        end = time.time() + seconds
        while time.time() < end:
            time.sleep(0.5)
            r = call("Runtime.evaluate", {"expression": "document.title", "returnByValue": True},
                     session=session)
            title = r.get("result", {}).get("value")
            if until and title and until.search(title):
                break
    finally:
        try:
            call("Browser.close")
        except Exception:
            pass
        proc.wait(timeout=10)
    for line in console:
        print(f"CONSOLE {line}", file=sys.stderr)
    print(title if title is not None else "")
    if title is None or (until and not until.search(title)):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
