"""Benchmark: response time of `wavegrity explore` after a change (issue #13: < 0.5 s, warm).

The thesis tensegrity case, 60 s regular wave (dt = 0.05 s), the live sweep
over pto.damping with 50 points (one evaluate_batch call, plus the current
configuration). A change is a new pto.damping.

1. In process, through the page's own code path: ``Explorer.compute`` (validate,
   simulate, build and assign every view's data to its Bokeh model, run the
   sweep, render the power panel), without a server.
2. Through the browser (if /usr/bin/chromium exists): the server in a
   subprocess, headless Chromium through Playwright; the time from setting the
   numeric field in the page to the page showing the result of that change
   (the status of its generation idle: plots, power, flags and sweep updated),
   measured inside the page with performance.now().

Run: .venv/bin/python benchmarks/bench_explore.py [--repeat 10] [--no-browser]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "examples" / "thesis_tensegrity.toml"
sys.path.insert(0, str(ROOT / "tests"))
from _browser import CHROMIUM, CHROMIUM_ARGS  # noqa: E402  the browser tests' Chromium and its flags

_BROWSER_JS = """async (value) => {
  const field = [...Bokeh.documents[0].all_models].find(m => (m.css_classes || []).includes('wg-field-pto-damping'));
  const deep = (root, sel) => {
    const hit = root.querySelector(sel);
    if (hit) return hit;
    for (const el of root.querySelectorAll('*')) {
      if (el.shadowRoot) { const f = deep(el.shadowRoot, sel); if (f) return f; }
    }
    return null;
  };
  const root = deep(document, '[data-wg=status]').getRootNode();  // the status pane's shadow root
  const read = () => {
    const e = root.querySelector('[data-wg=status]');
    return {state: e.dataset.state, gen: +e.dataset.generation, req: +e.dataset.requested};
  };
  const before = read().req;
  const series = Bokeh.documents[0].get_model_by_name('wg-series');
  let first = null;
  const t0 = performance.now();
  series.connect(series.properties.data.change, () => { if (first === null) first = performance.now() - t0; });
  field.value = value;
  return await new Promise((resolve, reject) => {
    const poll = () => {
      const s = read();
      if (s.req > before && s.gen === s.req && s.state !== 'busy') { resolve([performance.now() - t0, root.querySelector('[data-wg=status]').textContent, first]); return; }
      if (performance.now() - t0 > 30000) { reject(new Error('timeout')); return; }
      setTimeout(poll, 2);
    };
    poll();
  });
}"""


def summary(times):
    return f"median {statistics.median(times):.3f} s, min {min(times):.3f} s, max {max(times):.3f} s over {len(times)} changes"


def bench_in_process(raw, source, repeat):
    from wavegrity.explore.app import Explorer

    ex = Explorer(raw, source, doc=None, start_worker=False)
    ex.compute()  # warm: JIT cache, hydrodynamic memo
    for v in (50.0, 75.0):
        ex.widgets["pto.damping"].field.value = v
        ex.compute()
    totals, sims, sweeps = [], [], []
    for i in range(repeat):
        ex.widgets["pto.damping"].field.value = 100.0 + 90.0 * i
        t0 = time.perf_counter()
        ex.compute()
        totals.append(time.perf_counter() - t0)
        sims.append(ex.timings["simulate"] + ex.timings["apply_simulate"])
        sweeps.append(ex.timings["sweep"])
        assert not ex.last_error, ex.last_error
    assert len(ex.src_sweep.data["x"]) == 50
    return totals, sims, sweeps


def bench_browser(case_path, repeat):
    from playwright.sync_api import sync_playwright

    proc = subprocess.Popen(
        [sys.executable, "-m", "wavegrity", "explore", str(case_path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    url = []

    def reader():
        for line in proc.stdout:
            m = re.search(r"at (http://127\.0\.0\.1:\d+/)", line)
            if m:
                url.append(m.group(1))

    threading.Thread(target=reader, daemon=True).start()
    deadline = time.monotonic() + 180
    while not url and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
    if not url:
        proc.kill()
        raise RuntimeError("the explorer did not start")
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1500, "height": 1000})
            t0 = time.perf_counter()
            page.goto(url[0])
            page.wait_for_selector("[data-wg=status][data-state=idle]", timeout=120000)
            t_load = time.perf_counter() - t0
            for v in (50.0, 75.0):  # warm
                page.evaluate(_BROWSER_JS, v)
            times, server, first = [], [], []
            for i in range(repeat):
                ms, text, ms_first = page.evaluate(_BROWSER_JS, 100.0 + 90.0 * i)
                times.append(ms / 1000.0)
                if ms_first is not None:
                    first.append(ms_first / 1000.0)
                m = re.search(r"\(([\d.]+) s\)", text)
                if m:
                    server.append(float(m.group(1)))
            browser.close()
    finally:
        proc.terminate()
        proc.wait(10)
    return t_load, times, server, first


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--no-browser", action="store_true")
    args = ap.parse_args()

    from wavegrity.explore.state import load_raw, to_toml

    print(f"machine: {describe()}")
    print(
        f"date: {time.strftime('%Y-%m-%d')}; load average at start {os.getloadavg()[0]:.2f} (a shared machine: other jobs slow the figures)"
    )
    import bokeh
    import numba
    import panel

    print(
        f"numba {numba.__version__} ({numba.get_num_threads()} threads), panel {panel.__version__}, bokeh {bokeh.__version__}"
    )
    raw, source = load_raw(CASE)
    raw["simulation"]["duration"] = 60.0
    print(
        f"case: {CASE.name}, simulation.duration = 60 s, time_step {raw['simulation']['time_step']} s; change: pto.damping; live sweep: pto.damping 0-2000 N*s/m, 50 points"
    )
    totals, sims, sweeps = bench_in_process(raw, source, args.repeat)
    print(f"in process (Explorer.compute, the page's code path, no server): total {summary(totals)}")
    print(
        f"  of which simulation + views: median {statistics.median(sims):.3f} s; live sweep (one evaluate_batch of 51): median {statistics.median(sweeps):.3f} s"
    )
    if args.no_browser or not os.path.exists(CHROMIUM):
        print("browser: skipped" + ("" if args.no_browser else f" ({CHROMIUM} absent; `make chromium`)"))
        return
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "thesis60.toml"
        path.write_text(to_toml(raw, header="thesis tensegrity case, 60 s"))
        assert tomllib.loads(path.read_text())["simulation"]["duration"] == 60.0
        t_load, times, server, first = bench_browser(path, args.repeat)
    print(f"browser (headless Chromium, change typed in the page -> page shows its result): {summary(times)}")
    if server:
        print(
            f"  of which the server's computation (as the page's status reports it): median {statistics.median(server):.3f} s"
        )
    if first:
        print(
            f"  first views (time series, animation, power) in the page: median {statistics.median(first):.3f} s; the sweep and flags follow"
        )
    print(f"  first page load until the first result shown: {t_load:.2f} s")
    print(f"load average at end {os.getloadavg()[0]:.2f}")
    goal = statistics.median(times) < 0.5 and statistics.median(totals) < 0.5
    print(f"goal < 0.5 s (median): {'met' if goal else 'NOT met'}")


if __name__ == "__main__":
    main()
