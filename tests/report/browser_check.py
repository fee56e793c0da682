#!/usr/bin/env python3
"""Load one of embank's self-contained HTML reports in a real headless Chromium and check it.

    browser_check.py PAGE.html [--chromium PATH] [--table ID:MIN_ROWS ...] [--min-images N]
                     [--timeout S]

The page is opened as a file:// URL in a fresh headless Chromium (own temporary profile,
networking blocked: every host name resolves to nothing and every proxy goes to a dead
port), driven over the Chrome DevTools Protocol through a minimal WebSocket client written
here, so that only Python's standard library is needed. Checked in the browser:

  * offline: no request leaves file:// (data:, blob: and about: URLs are local too; the
    Network domain's requestWillBeSent events), and no <img>/<script>/<link>/<iframe>/
    <source>/<video>/<audio>/<embed>/<object> in the DOM points at http(s);
  * no console errors and no uncaught JavaScript: Runtime.consoleAPICalled of type error
    or assert, Runtime.exceptionThrown (uncaught exceptions, window.onerror, unhandled
    promise rejections), Log.entryAdded of level error (failed resource loads and such),
    and the window "error"/"unhandledrejection" events recorded by a script injected
    before the page's own;
  * every <img> decodes (after the load event: complete, naturalWidth and naturalHeight
    > 0, and img.decode() resolves), and there are at least --min-images of them;
  * each --table ID:MIN_ROWS names a <table id="ID"> with at least MIN_ROWS data rows
    (rows that hold a <td>; header rows of <th> only do not count).

Chromium: --chromium PATH, else $EMBANK_CHROMIUM, else chromium, chromium-browser or
google-chrome on PATH (a --chromium or $EMBANK_CHROMIUM that is not an executable is not
replaced by one on PATH: it skips, so EMBANK_CHROMIUM=/nonexistent turns the check off). It runs with --no-sandbox (the page is a local file and the network
is blocked; the sandbox does not start as root or in most containers). The browser and
everything it started are killed (its own process group, plus any process still naming the
temporary profile) and the profile removed on every exit, failures and timeouts included.

Exit status: 0 every check passed (one summary line on stdout); 1 a check failed (one line
per failed check on stderr), the browser did not start or --timeout ran out; 2 bad
arguments or no such page; 77 no Chromium found ("chromium not found: skipped" on stderr,
ctest's SKIP_RETURN_CODE).

Example: tests/report/browser_check.py out/report.html --min-images 5 --table tab-residual:1
"""

import argparse
import base64
import ctypes
import hashlib
import json
import os
import pathlib
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

SKIP = 77
LOCAL_SCHEMES = ("file:", "data:", "blob:", "about:")

# Runs before the page's own scripts in every document: keeps the window error and
# unhandled-rejection events, and the resource loads that fail, for the final check.
INJECTED = r"""
(() => {
  const errs = (window.__embankErrors = []);
  window.addEventListener("error", (e) => {
    const t = e.target;
    if (t && t !== window && t.tagName) {
      const url = String(t.currentSrc || t.src || t.href || "");
      errs.push(`resource failed to load: <${t.tagName.toLowerCase()}> ${url.slice(0, 100)}`);
    } else {
      errs.push(`window.onerror: ${e.message} (${e.filename || "?"}:${e.lineno || 0})`);
    }
  }, true);
  window.addEventListener("unhandledrejection", (e) => {
    const r = e.reason;
    errs.push(`unhandled rejection: ${r && r.message ? r.message : String(r)}`);
  });
})();
"""

# Evaluated after the load event; resolves to a JSON string with everything the DOM says.
CHECK = r"""
(async (tables) => {
  const short = (s) => (s.length > 100 ? s.slice(0, 100) + "..." : s);
  const imgs = Array.from(document.images);
  for (const img of imgs) {
    if (img.loading === "lazy") img.loading = "eager";  // a lazy image may never load headless
  }
  const images = [];
  for (const [i, img] of imgs.entries()) {
    if (!img.complete) {
      await new Promise((ok) => {
        img.addEventListener("load", ok, { once: true });
        img.addEventListener("error", ok, { once: true });
        setTimeout(ok, 5000);
      });
    }
    let decodeError = null;
    try { await img.decode(); } catch (e) { decodeError = String(e && e.message ? e.message : e); }
    const src = img.getAttribute("src") || "";
    images.push({
      index: i, id: img.id || (img.closest("figure") && img.closest("figure").id) || "",
      src: short(src), complete: img.complete, width: img.naturalWidth,
      height: img.naturalHeight, decodeError,
    });
  }
  const remote = [];
  const attrs = { img: ["src", "srcset"], script: ["src"], link: ["href"], iframe: ["src"],
                  source: ["src", "srcset"], video: ["src", "poster"], audio: ["src"],
                  embed: ["src"], object: ["data"], input: ["src"] };
  for (const [tag, names] of Object.entries(attrs)) {
    for (const el of document.getElementsByTagName(tag)) {
      for (const name of names) {
        const v = (el.getAttribute(name) || "").trim();
        if (/(^|[\s,])(https?:)?\/\//i.test(v)) remote.push(`<${tag} ${name}="${short(v)}">`);
      }
    }
  }
  for (const e of performance.getEntriesByType("resource")) {
    if (/^https?:/i.test(e.name)) remote.push(`resource entry ${short(e.name)}`);
  }
  const tableResults = [];
  for (const [id, min] of tables) {
    const el = document.getElementById(id);
    if (!el) { tableResults.push({ id, min, found: false }); continue; }
    const isTable = el.tagName === "TABLE";
    const rows = isTable
      ? Array.from(el.rows).filter((r) => Array.from(r.cells).some((c) => c.tagName === "TD")).length
      : 0;
    tableResults.push({ id, min, found: true, tag: el.tagName.toLowerCase(), rows });
  }
  return JSON.stringify({
    url: location.href, readyState: document.readyState, images, remote,
    tables: tableResults, errors: window.__embankErrors || [],
  });
})
"""


class CheckError(Exception):
    """The browser could not be driven (did not start, timed out, closed the socket)."""


class Deadline:
    def __init__(self, seconds):
        self.end = time.monotonic() + seconds
        self.seconds = seconds

    def left(self, what):
        left = self.end - time.monotonic()
        if left <= 0:
            raise CheckError(f"timed out after {self.seconds:g} s {what}")
        return left


class WebSocket:
    """A minimal RFC 6455 client: handshake, masked text frames out, any frames in."""

    GUID = b"258EAFA5-E914-47DA-95CA-C5AB0DC85B11"

    def __init__(self, host, port, path, deadline):
        self.deadline = deadline
        self.sock = socket.create_connection((host, port), timeout=deadline.left("connecting"))
        key = base64.b64encode(os.urandom(16))
        self.sock.sendall(
            (f"GET {path} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
             f"Connection: Upgrade\r\nSec-WebSocket-Key: {key.decode()}\r\n"
             "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            self._fill("in the WebSocket handshake")
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        lines = head.decode("latin-1").split("\r\n")
        if " 101 " not in lines[0] + " ":
            raise CheckError(f"WebSocket handshake refused: {lines[0]}")
        headers = {k.strip().lower(): v.strip() for k, _, v in (l.partition(":") for l in lines[1:])}
        want = base64.b64encode(hashlib.sha1(key + self.GUID).digest()).decode()
        if headers.get("sec-websocket-accept") != want:
            raise CheckError("WebSocket handshake: wrong Sec-WebSocket-Accept")

    def _fill(self, what):
        self.sock.settimeout(self.deadline.left(what))
        try:
            data = self.sock.recv(1 << 16)
        except socket.timeout:
            raise CheckError(f"timed out after {self.deadline.seconds:g} s {what}") from None
        if not data:
            raise CheckError(f"the browser closed the DevTools connection {what}")
        self.buf += data

    def _take(self, n, what):
        while len(self.buf) < n:
            self._fill(what)
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def _send_frame(self, opcode, payload):
        n = len(payload)
        if n < 126:
            head = struct.pack("!BB", 0x80 | opcode, 0x80 | n)
        elif n < 1 << 16:
            head = struct.pack("!BBH", 0x80 | opcode, 0x80 | 126, n)
        else:
            head = struct.pack("!BBQ", 0x80 | opcode, 0x80 | 127, n)
        mask = os.urandom(4)
        # XOR with the repeated mask, as one big integer (fast enough for any payload here).
        reps = mask * (n // 4 + 1)
        masked = (int.from_bytes(payload, "big") ^ int.from_bytes(reps[:n], "big")).to_bytes(n, "big") if n else b""
        self.sock.settimeout(self.deadline.left("sending to the browser"))
        self.sock.sendall(head + mask + masked)

    def send_text(self, text):
        self._send_frame(0x1, text.encode("utf-8"))

    def recv_text(self, what):
        """The next whole text message (fragments joined; pings answered)."""
        parts, opcode0 = [], None
        while True:
            b0, b1 = self._take(2, what)
            fin, opcode = b0 & 0x80, b0 & 0x0F
            n = b1 & 0x7F
            if n == 126:
                (n,) = struct.unpack("!H", self._take(2, what))
            elif n == 127:
                (n,) = struct.unpack("!Q", self._take(8, what))
            mask = self._take(4, what) if b1 & 0x80 else None
            payload = self._take(n, what)
            if mask:
                payload = bytes(c ^ mask[i % 4] for i, c in enumerate(payload))
            if opcode == 0x8:
                raise CheckError(f"the browser closed the DevTools connection {what}")
            if opcode == 0x9:
                self._send_frame(0xA, payload)
                continue
            if opcode == 0xA:
                continue
            if opcode in (0x1, 0x2):
                opcode0, parts = opcode, [payload]
            elif opcode == 0x0:
                parts.append(payload)
            if fin and opcode0 is not None:
                return b"".join(parts).decode("utf-8")

    def close(self):
        try:
            self._send_frame(0x8, struct.pack("!H", 1000))
        except (OSError, CheckError):
            pass
        self.sock.close()


class Session:
    """CDP commands over the browser's WebSocket, with one attached page (flat sessions)."""

    def __init__(self, ws):
        self.ws, self.next_id, self.events, self.session_id = ws, 0, [], None

    def call(self, method, params=None, session=True, what=None):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session and self.session_id:
            msg["sessionId"] = self.session_id
        self.ws.send_text(json.dumps(msg))
        while True:
            reply = json.loads(self.ws.recv_text(what or f"waiting for {method}"))
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise CheckError(f"{method}: {reply['error'].get('message', reply['error'])}")
                return reply.get("result", {})
            if "method" in reply:
                self.events.append(reply)

    def wait_event(self, method, what):
        for ev in self.events:
            if ev["method"] == method:
                return ev
        while True:
            ev = json.loads(self.ws.recv_text(what))
            if "method" in ev:
                self.events.append(ev)
                if ev["method"] == method:
                    return ev

    def drain(self, seconds):
        """Keep the events that arrive within the next few moments (late console errors)."""
        overall, self.ws.deadline = self.ws.deadline, Deadline(seconds)
        try:
            while True:
                ev = json.loads(self.ws.recv_text("draining events"))
                if "method" in ev:
                    self.events.append(ev)
        except CheckError:
            return
        finally:
            self.ws.deadline = overall


def find_chromium(given):
    """(path, None) or (None, why). An explicit --chromium or $EMBANK_CHROMIUM is the only
    one tried (EMBANK_CHROMIUM=/nonexistent skips on purpose); else the usual names on PATH."""
    for cand, origin in ((given, "--chromium"), (os.environ.get("EMBANK_CHROMIUM"), "$EMBANK_CHROMIUM")):
        if cand:
            path = shutil.which(cand)
            return (path, None) if path else (None, f"{origin} {cand} is not an executable")
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path, None
    return None, "none of chromium, chromium-browser, google-chrome on PATH"


def _child_setup():
    """In the child before exec: own process group, and die with this script (Linux)."""
    os.setsid()
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _pids_naming(text):
    """Processes whose command line names text (the temporary profile) — all ours."""
    out = []
    for d in os.listdir("/proc") if os.path.isdir("/proc") else []:
        if not d.isdigit() or int(d) == os.getpid():
            continue
        try:
            with open(f"/proc/{d}/cmdline", "rb") as f:
                if text.encode() in f.read():
                    out.append(int(d))
        except OSError:
            pass
    return out


def stop_browser(proc, profile):
    if proc is not None:
        for sig in (signal.SIGTERM, signal.SIGKILL):
            try:
                os.killpg(proc.pid, sig)
            except (ProcessLookupError, PermissionError):
                pass
            try:
                proc.wait(timeout=3)
                break
            except subprocess.TimeoutExpired:
                continue
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # helpers that outlived the browser itself
        except (ProcessLookupError, PermissionError):
            pass
    for _ in range(20):  # a helper that left the group (crashpad) still names the profile
        pids = _pids_naming(profile)
        if not pids:
            break
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        time.sleep(0.05)
    for _ in range(10):
        shutil.rmtree(profile, ignore_errors=True)
        if not os.path.exists(profile):
            break
        time.sleep(0.1)


def start_browser(chromium, profile, deadline):
    cmd = [chromium, "--headless=new", "--no-sandbox", "--remote-debugging-port=0",
           f"--user-data-dir={profile}", "--host-resolver-rules=MAP * ~NOTFOUND",
           "--proxy-server=127.0.0.1:9", "--no-first-run",
           "--no-default-browser-check", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--disable-extensions",
           "--disable-default-apps", "--disable-domain-reliability", "--disable-breakpad",
           "--disable-crash-reporter", "--metrics-recording-only", "--mute-audio",
           "--disable-gpu", "--disable-dev-shm-usage", "--password-store=basic",
           "--use-mock-keychain", "--window-size=1280,1024", "about:blank"]
    err = open(os.path.join(profile, "chromium.stderr"), "wb")
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err,
                            preexec_fn=_child_setup, close_fds=True)
    err.close()
    port_file = os.path.join(profile, "DevToolsActivePort")
    while True:
        try:
            lines = open(port_file).read().split("\n")
            if len(lines) >= 2 and lines[0].strip().isdigit() and lines[1].startswith("/"):
                return proc, int(lines[0]), lines[1].strip()
        except OSError:
            pass
        # Or from stderr: "DevTools listening on ws://127.0.0.1:PORT/devtools/browser/ID".
        try:
            text = open(os.path.join(profile, "chromium.stderr"), errors="replace").read()
        except OSError:
            text = ""
        for line in text.splitlines():
            if "DevTools listening on ws://" in line:
                rest = line.split("ws://", 1)[1]
                hostport, _, path = rest.partition("/")
                return proc, int(hostport.rsplit(":", 1)[1]), "/" + path.strip()
        if proc.poll() is not None:
            tail = " | ".join(l for l in text.splitlines()[-3:])
            raise CheckError(f"chromium exited with status {proc.returncode} before DevTools "
                             f"started: {tail}")
        if time.monotonic() > deadline.end:
            raise CheckError(f"timed out after {deadline.seconds:g} s waiting for chromium's "
                             "DevTools port")
        time.sleep(0.05)


def describe_remote(obj):
    if not isinstance(obj, dict):
        return str(obj)
    if obj.get("description"):
        return obj["description"].split("\n")[0]
    return str(obj.get("value", obj.get("type", "?")))


def one_line(text, n=200):
    text = " ".join(str(text).split())
    return text if len(text) <= n else text[:n] + "..."


def run_checks(page, chromium, tables, min_images, timeout):
    deadline = Deadline(timeout)
    profile = tempfile.mkdtemp(prefix="embank-browser-")
    proc, ws = None, None
    try:
        proc, port, path = start_browser(chromium, profile, deadline)
        ws = WebSocket("127.0.0.1", port, path, deadline)
        s = Session(ws)
        target = s.call("Target.createTarget", {"url": "about:blank"}, session=False)["targetId"]
        s.session_id = s.call("Target.attachToTarget", {"targetId": target, "flatten": True},
                              session=False)["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            s.call(f"{domain}.enable")
        s.call("Page.addScriptToEvaluateOnNewDocument", {"source": INJECTED})
        url = pathlib.Path(page).resolve().as_uri()
        nav = s.call("Page.navigate", {"url": url})
        failures = []
        if nav.get("errorText"):
            failures.append(f"navigation to {url} failed: {nav['errorText']}")
            return failures, None
        s.wait_event("Page.loadEventFired", "waiting for the page's load event")
        res = s.call("Runtime.evaluate", {
            "expression": f"({CHECK})({json.dumps(tables)})", "awaitPromise": True,
            "returnByValue": True}, what="checking images and tables")
        if "exceptionDetails" in res:
            failures.append("the check script failed: "
                            + one_line(describe_remote(res["exceptionDetails"].get("exception", {}))
                                       or res["exceptionDetails"].get("text")))
            return failures, None
        dom = json.loads(res["result"]["value"])
        s.drain(0.3)
    finally:
        if ws is not None:
            ws.close()
        stop_browser(proc, profile)

    # What the protocol reported while the page loaded.
    console_seen, seen = 0, set()

    def fail(msg):
        if msg not in seen:
            seen.add(msg)
            failures.append(msg)

    for ev in s.events:
        m, p = ev["method"], ev.get("params", {})
        if m == "Runtime.consoleAPICalled":
            console_seen += 1
            if p.get("type") in ("error", "assert"):
                text = " ".join(describe_remote(a) for a in p.get("args", []))
                fail(f"console.{p['type']}: {one_line(text)}")
        elif m == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            text = describe_remote(d.get("exception")) if d.get("exception") else d.get("text", "")
            where = f" ({d.get('url') or 'page'}:{d.get('lineNumber', 0) + 1})"
            kind = "unhandled promise rejection" if "in promise" in d.get("text", "") else "uncaught exception"
            fail(f"{kind}: {one_line(text)}{where}")
        elif m == "Log.entryAdded":
            console_seen += 1
            e = p.get("entry", {})
            if e.get("level") == "error":
                fail(f"console error ({e.get('source', '?')}): {one_line(e.get('text', ''))}"
                     + (f" [{one_line(e['url'], 100)}]" if e.get("url") else ""))
        elif m == "Network.requestWillBeSent":
            req_url = p.get("request", {}).get("url", "")
            if not req_url.lower().startswith(LOCAL_SCHEMES):
                fail(f"network request outside file://: {one_line(req_url, 120)}")
    for msg in dom["errors"]:
        # window.onerror duplicates Runtime.exceptionThrown; keep the resource and rejection ones.
        if not msg.startswith("window.onerror:"):
            fail(one_line(msg))
    for r in dom["remote"]:
        fail(f"loads from the network: {r}")
    bad = 0
    for im in dom["images"]:
        ok = im["complete"] and im["width"] > 0 and im["height"] > 0 and not im["decodeError"]
        if not ok:
            bad += 1
            name = f"#{im['index']}" + (f" ({im['id']})" if im["id"] else "")
            why = im["decodeError"] or ("not complete" if not im["complete"] else "0x0 natural size")
            fail(f"image {name} does not decode: {why} [{im['src']}]")
    if len(dom["images"]) < min_images:
        fail(f"{len(dom['images'])} images in the page, expected at least {min_images}")
    for t in dom["tables"]:
        if not t["found"]:
            fail(f"no element with id=\"{t['id']}\" (expected a table with >= {t['min']} data rows)")
        elif t["tag"] != "table":
            fail(f"id=\"{t['id']}\" is a <{t['tag']}>, not a <table>")
        elif t["rows"] < t["min"]:
            fail(f"table #{t['id']} has {t['rows']} data rows, expected at least {t['min']}")
    summary = (f"{len(dom['images'])} images decoded ({bad} bad), {len(dom['tables'])} tables "
               f"checked, {console_seen} console messages seen")
    return failures, summary


def parse_table(spec):
    ident, sep, n = spec.rpartition(":")
    if not sep or not ident or not n.isdigit():
        raise argparse.ArgumentTypeError(f"expected ID:MIN_ROWS, got {spec!r}")
    return ident, int(n)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("page", help="the HTML file to load")
    ap.add_argument("--chromium", help="the browser (else $EMBANK_CHROMIUM, chromium, ... on PATH)")
    ap.add_argument("--table", action="append", default=[], type=parse_table, metavar="ID:MIN_ROWS",
                    help="a <table id=ID> with at least MIN_ROWS data rows (repeatable)")
    ap.add_argument("--min-images", type=int, default=0, metavar="N",
                    help="at least N <img> in the page (default 0)")
    ap.add_argument("--timeout", type=float, default=60.0, metavar="S",
                    help="give up after S seconds in all (default 60)")
    args = ap.parse_args(argv)
    if not os.path.isfile(args.page):
        print(f"browser_check: no such page: {args.page}", file=sys.stderr)
        return 2
    chromium, why = find_chromium(args.chromium)
    if not chromium:
        print(f"chromium not found: skipped ({why})", file=sys.stderr)
        return SKIP

    # A SIGTERM/SIGINT/SIGHUP (ctest, Ctrl-C) still ends in the finally that kills the browser.
    def on_signal(signum, _frame):
        raise CheckError(f"stopped by signal {signum}")
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(sig, on_signal)

    try:
        failures, summary = run_checks(args.page, chromium, args.table, args.min_images, args.timeout)
    except (CheckError, OSError) as e:
        print(f"browser_check: {args.page}: {one_line(e, 300)}", file=sys.stderr)
        return 1
    if failures:
        for f in failures:
            print(f"FAIL: {f}", file=sys.stderr)
        return 1
    print(f"browser_check: {args.page}: ok: {summary}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
