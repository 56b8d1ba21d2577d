"""Open built pages in headless Chromium and check that they work offline.

Usage: python scripts/offline_check.py [--shots DIR] PAGE...   (PAGE relative to _build/html)

Serves _build/html on 127.0.0.1, loads each page with Playwright driving the
system Chromium, and fails if a page requests anything that is not on
127.0.0.1, if MathJax did not typeset the page's math, or if the page has saved
widget state but no widget got drawn. Run it under `unshare -n` to be sure
that nothing could have come from the network.
"""
import argparse, functools, http.server, shutil, sys, threading
from pathlib import Path
from playwright.sync_api import sync_playwright

HTML = Path(__file__).resolve().parent.parent / "_build" / "html"
FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("pages", nargs="+")
    ap.add_argument("--shots", type=Path, help="save a full-page PNG of each page here")
    args = ap.parse_args()
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *a):
            pass
    handler = functools.partial(Quiet, directory=str(HTML))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_port}/"
    failures, failed_pages = [], 0
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=FLAGS)
        for page_path in args.pages:
            page = browser.new_page(viewport={"width": 1200, "height": 900})
            foreign, errors, missing = [], [], []
            page.on("request", lambda r: r.url.startswith(base) or r.url.startswith("data:") or foreign.append(r.url))
            # jupyter-book 1 declares sphinx-thebe's THEBE_JS_URL twice on every page (harmless)
            page.on("pageerror", lambda e: "THEBE_JS_URL" in str(e) or errors.append(str(e)))
            page.on("response", lambda r: r.status >= 400 and not r.url.endswith("/favicon.ico") and missing.append(r.url))
            page.goto(base + page_path, wait_until="networkidle")
            has_math = page.locator(".math").count() > 0
            if has_math:
                page.wait_for_function("window.MathJax && MathJax.startup && MathJax.startup.promise", timeout=15000)
                page.evaluate("MathJax.startup.promise")
            typeset = page.locator("mjx-container").count()
            states = page.locator('script[type="application/vnd.jupyter.widget-state+json"]').count()
            if states:
                page.wait_for_selector(".jupyter-widgets", timeout=15000)
            widgets = page.locator(".jupyter-widgets").count()
            if args.shots:
                args.shots.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(args.shots / (page_path.replace("/", "_") + ".png")), full_page=True)
            print(f"{page_path}: math typeset {typeset}, widgets {widgets}, foreign requests {len(foreign)}, missing files {len(missing)}, js errors {len(errors)}")
            before = len(failures)
            for what, bad in [("foreign request", foreign), ("js error", errors), ("missing file", missing)]:
                failures += [f"{page_path}: {what}: {x}" for x in bad]
            if has_math and not typeset:
                failures.append(f"{page_path}: math not typeset")
            if states and not widgets:
                failures.append(f"{page_path}: widget state but no widget drawn")
            failed_pages += len(failures) > before
            page.close()
        browser.close()
    server.shutdown()
    if failures:
        print("\n".join(failures))
    print(f"browser: {len(args.pages) - failed_pages} passed, {failed_pages} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
