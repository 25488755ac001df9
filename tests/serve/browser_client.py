#!/usr/bin/python3
"""Drives the asking page in headless chromium through the DevTools protocol over a pipe
(--remote-debugging-pipe: NUL-separated JSON on the browser's fds 3 and 4; no websocket, no
download). Run by tests/serve/browser_test.cpp with Debian's /usr/bin/python3.

  browser_client.py --chromium PATH --url URL --out DIR answer --episodes A,B,C
      For each episode: open the page, choose it (policy MC, epsilon 1: the agent asks at every
      step), press Start, and answer: the first question by clicking marker 1 on the snapshot,
      the second by pressing the number key of marker 2 (1 if it has one marker only), the third
      by pressing 0 (stop here). The third episode is left after its first answer (to be resumed).
      Writes DIR/answer.json: per episode the session id and each answer with the viewpoint the
      marker stood for, and the states the page showed; DIR/page.png, a screenshot while asking.
  browser_client.py ... resume --session ID
      Opens URL#session=ID, reads the question shown, stops there (clicking "Stop here"), writes
      DIR/resume.json and DIR/summary.png.
Prints the JavaScript errors and CSP violations it saw (as "errors" in the JSON)."""

import argparse
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time


class Browser:
    def __init__(self, chromium, width=1280, height=1100):
        self.profile = tempfile.mkdtemp(prefix="justask_chromium_")
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()
        args = [chromium, "--headless=new", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
                "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--mute-audio",
                "--user-data-dir=" + self.profile, "--window-size=%d,%d" % (width, height), "about:blank"]
        # The shell puts the pipe ends on fds 3 (commands in) and 4 (replies out), then execs.
        # Chromium never gets LD_PRELOAD: under AddressSanitizer (scripts/sanitize.sh) the Python
        # tests preload the ASan runtime, which in the uninstrumented browser would report its leaks.
        env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
        self.proc = subprocess.Popen(["/bin/sh", "-c", 'exec "$0" "$@" 3<&%d 4>&%d' % (to_browser_r, from_browser_w)] + args,
                                     pass_fds=(to_browser_r, from_browser_w), stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL, env=env)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.buf = b""
        self.next_id = 0
        self.session = None
        self.errors = []
        target = self.send("Target.createTarget", {"url": "about:blank"}, session=False)["targetId"]
        self.session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True}, session=False)["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            self.send(domain + ".enable")
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})

    def _read_message(self, timeout):
        deadline = time.time() + timeout
        while b"\0" not in self.buf:
            if time.time() > deadline:
                raise TimeoutError("no message from chromium")
            chunk = os.read(self.from_browser, 1 << 16)
            if not chunk:
                raise RuntimeError("chromium closed the pipe")
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=True, timeout=60):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self.to_browser, json.dumps(msg).encode() + b"\0")
        while True:
            reply = self._read_message(timeout)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError("%s: %s" % (method, reply["error"]))
                return reply.get("result", {})
            self._event(reply)

    def _event(self, ev):
        method = ev.get("method")
        if method == "Runtime.exceptionThrown":
            self.errors.append(ev["params"]["exceptionDetails"].get("text", "exception"))
        elif method == "Log.entryAdded" and ev["params"]["entry"].get("level") == "error":
            self.errors.append(ev["params"]["entry"].get("text", ""))
        elif method == "Runtime.consoleAPICalled" and ev["params"].get("type") == "error":
            self.errors.append(str(ev["params"].get("args")))

    def js(self, expression):
        r = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True, "awaitPromise": True})
        if "exceptionDetails" in r:
            raise RuntimeError("JS error in %s: %s" % (expression, r["exceptionDetails"]))
        return r["result"].get("value")

    def wait(self, expression, timeout=90, what=None):
        deadline = time.time() + timeout
        while time.time() < deadline:
            value = self.js(expression)
            if value:
                return value
            time.sleep(0.05)
        raise TimeoutError("waited for " + (what or expression))

    def navigate(self, url):
        # Marks the old document, so that the wait below sees the new one only.
        self.js("window.justaskOldPage = true")
        self.send("Page.navigate", {"url": url})
        self.wait("!window.justaskOldPage && document.readyState === 'complete' && !!document.getElementById('episode')",
                  what="the page")

    def click_element(self, selector):
        x, y = self.wait("(() => { const e = document.querySelector(%s); if (!e) return null;"
                         " e.scrollIntoView({block: 'center'}); const r = e.getBoundingClientRect();"
                         " return r.width > 0 ? [r.left + r.width / 2, r.top + r.height / 2] : null; })()"
                         % json.dumps(selector), what=selector)
        for kind in ("mouseMoved", "mousePressed", "mouseReleased"):
            self.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1})

    def key(self, key):
        code = ("Digit" + key) if key.isdigit() else ("Key" + key.upper())
        vk = ord(key.upper())
        self.send("Input.dispatchKeyEvent", {"type": "keyDown", "key": key, "code": code, "text": key,
                                             "windowsVirtualKeyCode": vk})
        self.send("Input.dispatchKeyEvent", {"type": "keyUp", "key": key, "code": code, "windowsVirtualKeyCode": vk})

    def screenshot(self, path):
        data = self.send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": False})["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))

    def close(self):
        try:
            self.send("Browser.close", session=False, timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


STATE = "window.justaskState"


def question_on_screen(b, number):
    """Waits until question `number` is asked and its snapshot has loaded; returns the state."""
    b.wait("%s && %s.status === 'asking' && %s.question.number === %d && "
           "document.getElementById('snapshot').complete && "
           "Number(document.getElementById('snapshot').dataset.question) === %d" % (STATE, STATE, STATE, number, number),
           what="question %d on screen" % number)
    return b.js(STATE)


def wait_after(b, number):
    """Waits until the page shows what follows question `number` (the next one or the end)."""
    b.wait("%s && (%s.status === 'finished' || (%s.status === 'asking' && %s.question.number > %d))"
           % (STATE, STATE, STATE, STATE, number), what="the answer to question %d" % number)
    return b.js(STATE)


def answer_episodes(b, args):
    out = {"episodes": []}
    for i, episode in enumerate(args.episodes.split(",")):
        b.navigate(args.url)
        b.wait("document.querySelectorAll('#episode option').length > 0", what="the episode list")
        b.js("(() => { document.getElementById('episode').value = %s; const p = document.getElementById('policy');"
             " p.value = 'mc'; p.dispatchEvent(new Event('change')); document.getElementById('epsilon').value = '1';"
             " return true; })()" % json.dumps(episode))
        b.click_element("#start-button")
        state = question_on_screen(b, 0)
        record = {"episode": episode, "session": state["id"], "answers": []}
        if i == 0:
            b.wait("document.getElementById('panorama').dataset.drawn === '1'", what="the look-around panorama")
            b.screenshot(os.path.join(args.out, "page.png"))
        # Question 0: click marker 1 on the snapshot.
        q = state["question"]
        record["answers"].append({"question": 0, "label": 1, "how": "click", "at": q["viewpoint"],
                                  "target": q["candidates"][0]["viewpoint"]})
        b.click_element("#marker-1")
        state = wait_after(b, 0)
        if i < 2:
            # Question 1: the number key of marker 2 (or 1).
            q = question_on_screen(b, 1)["question"]
            label = 2 if len(q["candidates"]) >= 2 else 1
            record["answers"].append({"question": 1, "label": label, "how": "key", "at": q["viewpoint"],
                                      "target": q["candidates"][label - 1]["viewpoint"]})
            b.key(str(label))
            state = wait_after(b, 1)
            # Question 2: 0 = stop here.
            q = question_on_screen(b, 2)["question"]
            record["answers"].append({"question": 2, "label": 0, "how": "key", "at": q["viewpoint"], "target": q["viewpoint"]})
            b.key("0")
            state = b.wait("%s && %s.status === 'finished' && !document.getElementById('summary').classList.contains('hidden')"
                           " && document.querySelectorAll('#map polyline').length === 2 && %s" % (STATE, STATE, STATE),
                           what="the summary")
            record["summary"] = {"success": state["summary"]["success"], "questions": state["summary"]["questions"],
                                 "rows": b.js("document.querySelectorAll('#qa tbody tr').length"),
                                 "result": b.js("document.getElementById('result').textContent")}
        else:
            record["left_at"] = question_on_screen(b, 1)["question"]
        record["final"] = state
        out["episodes"].append(record)
    out["errors"] = b.errors
    with open(os.path.join(args.out, "answer.json"), "w") as f:
        json.dump(out, f, indent=1)


def resume(b, args):
    b.navigate(args.url + "#session=" + args.session)
    state = question_on_screen(b, 1)
    out = {"resumed": state}
    b.click_element("#stop-button")
    state = b.wait("%s && %s.status === 'finished' && %s" % (STATE, STATE, STATE), what="the end")
    b.wait("document.querySelectorAll('#map polyline').length === 2 && "
           "document.getElementById('panorama').dataset.drawn === '1'", what="the map and the panorama")
    b.screenshot(os.path.join(args.out, "summary.png"))
    out["final"] = state
    out["errors"] = b.errors
    with open(os.path.join(args.out, "resume.json"), "w") as f:
        json.dump(out, f, indent=1)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--chromium", required=True)
    p.add_argument("--url", required=True)
    p.add_argument("--out", required=True)
    sub = p.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("answer")
    a.add_argument("--episodes", required=True)
    r = sub.add_parser("resume")
    r.add_argument("--session", required=True)
    args = p.parse_args()
    b = Browser(args.chromium)
    try:
        (answer_episodes if args.cmd == "answer" else resume)(b, args)
    finally:
        b.close()


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # one clear line for the test's failure message
        print("browser_client: %s: %s" % (type(e).__name__, e), file=sys.stderr)
        sys.exit(1)
