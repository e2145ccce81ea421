"""`habanero serve` driven by headless Chromium, as a user would drive it (docs/serve.md).

Loads the page, imports an FSM string, edits a transition, sees the parser's message next to a
field given a bad value, runs the FSM, replays it to the end and compares the score the page
shows with `habanero simulate --json`; then opens a recording and a design folder's best FSM and
compares two replays. Screenshots of each stage go to --artifacts (kept by CTest's build folder).

Exit code 77 (CTest: skipped) when no Chromium is installed; .ci/run installs it.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

# The example of docs/fsm.md: three states, four transitions.
EXAMPLE = ("--nstates 3 --s0 0 --rwm0 20 --phe0 0 --n0 2 --n0x0 0 --c0x0 5 --p0x0 0.9 --l0x0 3 "
           "--f0x0 1 --n0x1 1 --c0x1 6 --p0x1 0.5 --f0x1 0 --s1 2 --clr1 3 --fov1 1 --vel1 1.0 "
           "--phe1 2 --n1 1 --n1x0 1 --c1x0 0 --p1x0 0.8 --s2 1 --phe2 2 --n2 1 --n2x0 0 "
           "--c2x0 4 --p2x0 0.05")

failures = []


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what, flush=True)
    if not condition:
        failures.append(what)


def js(value):
    return json.dumps(value)


def set_field(b, selector, text):
    """Selects the field's text and types over it, as a user would."""
    b.click(selector)
    b.evaluate(f"document.querySelector({js(selector)}).select()")
    b.type_text(text)


def set_select(b, selector, value):
    b.evaluate(f"(() => {{ const s = document.querySelector({js(selector)}); s.value = {js(value)};"
               " s.dispatchEvent(new Event('change', {bubbles: true})); })()")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--habanero", required=True)
    ap.add_argument("--artifacts", required=True)
    args = ap.parse_args()
    chromium = cdp.find_chromium()
    if chromium is None:
        print("SKIP: no Chromium (Debian package chromium) installed; .ci/run installs it")
        return 77
    os.makedirs(args.artifacts, exist_ok=True)
    for f in os.listdir(args.artifacts):
        if f.endswith(".png"):
            os.remove(os.path.join(args.artifacts, f))
    work = tempfile.mkdtemp(prefix="habanero-viewer-")
    hab = args.habanero
    try:
        rec = os.path.join(work, "recordings")
        os.makedirs(rec)
        subprocess.run([hab, "simulate", "--mission", "aggregation", "--profile", "abstract",
                        "--duration", "30", "--seed", "2", "--fsm",
                        "--nstates 1 --s0 0 --rwm0 5 --phe0 2", "--record",
                        os.path.join(rec, "explore.zip"), "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
        designs = os.path.join(work, "designs")
        subprocess.run([hab, "design", "--mission", "aggregation", "--profile", "abstract",
                        "--duration", "10", "--budget", "1008", "--out",
                        os.path.join(designs, "agg"), "--quiet"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        server = subprocess.Popen([hab, "serve", "--port", "0", "--recordings", rec, "--designs",
                                   designs, "--runs", os.path.join(work, "runs")],
                                  stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        line = server.stdout.readline()
        m = re.search(r"http://\S+", line)
        check(m is not None, f"the server prints its URL ({line.strip()!r})")
        if m is None:
            return 1
        url = m.group(0)
        profile = os.path.join(work, "chromium")
        os.makedirs(profile)
        b = cdp.Browser(chromium, profile)
        try:
            return drive(b, url, hab, args.artifacts)
        except cdp.CdpError as e:
            print(f"FAIL {e}")
            b.screenshot(os.path.join(args.artifacts, "failure.png"))
            return 1
        finally:
            b.close()
            server.terminate()
            server.wait(timeout=20)
            log = os.path.join(profile, "chromium.log")
            if os.path.exists(log):
                shutil.copy(log, os.path.join(args.artifacts, "chromium.log"))
    finally:
        shutil.rmtree(work, ignore_errors=True)


def drive(b, url, hab, artifacts):
    shot = lambda name: b.screenshot(os.path.join(artifacts, name))  # noqa: E731
    b.navigate(url)
    b.wait_for("document.body && document.body.dataset.ready === '1'", what="the page to load")
    check(b.evaluate("document.title").startswith("Habanero"), "the page loads")
    check(b.evaluate("document.querySelectorAll('#run-mission option').length") >= 4,
          "the missions are offered")
    shot("01-loaded.png")

    # Import the example string.
    set_field(b, "#fsm-string", EXAMPLE)
    b.click("#import")
    b.wait_for("document.querySelectorAll('#graph .node').length === 3 &&"
               " document.querySelector('#fsm-status').classList.contains('ok')",
               what="the imported string, checked")
    check(b.evaluate("document.querySelectorAll('#graph .node').length") == 3,
          "the imported machine has 3 states in the graph")
    check(b.evaluate("document.querySelectorAll('#graph .edge').length") == 4,
          "and 4 transitions")
    check(b.evaluate("document.querySelector('#fsm-string').value") == EXAMPLE,
          "the exported string is the imported one")

    # Edit a transition: state 0's second transition fires with p 0.25.
    set_field(b, "#k--p0x1", "0.25")
    b.wait_for("document.querySelector('#fsm-string').value.includes('--p0x1 0.25') &&"
               " document.querySelector('#fsm-status').classList.contains('ok')",
               what="the edited string")
    check("--p0x1 0.25" in b.evaluate("document.querySelector('#fsm-string').value"),
          "editing a transition's probability changes the string")
    # Its destination: state 0's first transition goes to state 2 instead of 1.
    set_select(b, "#k--n0x0", "2")
    b.wait_for("document.querySelector('#fsm-string').value.includes('--n0x0 1 --c0x0 5')",
               what="the new destination")
    check(True, "changing a transition's destination writes --n0x0 1 (state 2 among {1, 2})")

    # A bad value: the parser's message next to the field.
    set_field(b, "#k--p0x1", "1.5")
    b.wait_for("document.querySelector('#fsm-status').classList.contains('bad')",
               what="the validation error")
    err = b.evaluate("(() => { const f = document.querySelector('#k--p0x1').closest('.field');"
                     " const n = f.nextElementSibling;"
                     " return [f.classList.contains('invalid'), n && n.className, n && n.textContent]; })()")
    check(err[0], "the field at fault is marked")
    check(err[1] == "field-error inline" and "out of range [0, 1]" in err[2] and "--p0x1" in err[2],
          f"the parser's message stands next to it ({err[2]!r})")
    check(b.evaluate("document.querySelector('#run').disabled"), "an invalid FSM cannot be run")
    shot("02-validation-error.png")
    set_field(b, "#k--p0x1", "0.25")
    b.wait_for("document.querySelector('#fsm-status').classList.contains('ok')",
               what="the corrected string")
    check(b.evaluate("document.querySelectorAll('.field.invalid').length") == 0,
          "the mark goes when the value is corrected")

    # Run it: aggregation, physics, seed 3, 20 s.
    set_select(b, "#run-mission", "aggregation")
    set_select(b, "#run-profile", "physics")
    set_field(b, "#run-seed", "3")
    set_field(b, "#run-duration", "20")
    canonical = b.evaluate("document.querySelector('#fsm-string').value")
    b.click("#run")
    b.wait_for("document.querySelector('[data-viewer=\"A\"]') !== null", timeout=120,
               what="the run's replay")
    shot("03-run-replay-start.png")
    set_select(b, "#speed", "100")
    b.click("#play")
    b.wait_for("document.querySelector('#time-label').dataset.step === document.querySelector('#time').max",
               timeout=60, what="the replay to reach the end")
    check(b.evaluate("document.querySelector('#play').textContent") == "Play",
          "the replay stops at the end")
    label = b.evaluate("document.querySelector('#time-label').textContent")
    check(label.startswith("t = 20.0 s / 20.0 s"), f"and shows the end time ({label!r})")
    shot("04-run-replay-end.png")
    page_score = b.evaluate("document.querySelector('[data-viewer=\"A\"]').closest('figure')"
                            ".querySelector('[data-score]').dataset.score")
    cli = subprocess.run([hab, "simulate", "--mission", "aggregation", "--profile", "physics",
                          "--seed", "3", "--duration", "20", "--fsm", canonical, "--json"],
                         check=True, capture_output=True, text=True)
    cli_score = json.loads(cli.stdout)["score"]
    check(float(page_score) == cli_score,
          f"the score shown ({page_score}) is the CLI's ({cli_score!r})")
    check(b.evaluate("document.querySelector('#runs tbody tr td:nth-child(6)').textContent") ==
          page_score, "the runs table shows the same score")

    # Open a recording and compare it with the run.
    b.evaluate("(() => { for (const r of document.querySelectorAll('#recordings tbody tr'))"
               " if (r.textContent.includes('explore.zip')) r.querySelector('button').click(); })()")
    b.wait_for("(document.querySelector('figcaption b')||{}).textContent === 'A: explore.zip'",
               what="the recording to open")
    b.click("#runs tbody tr button:nth-child(2)")  # Compare
    b.wait_for("document.querySelectorAll('#canvases canvas').length === 2",
               what="two replays side by side")
    b.evaluate("(() => { const t = document.querySelector('#time'); t.value = t.max;"
               " t.dispatchEvent(new Event('input')); })()")
    check(True, "a recording and a run are shown side by side")
    shot("05-compare.png")

    # A design folder's best FSM into the editor.
    b.evaluate("(() => { const c = document.querySelector('.design .candidate');"
               " for (const x of c.querySelectorAll('button')) if (x.textContent === 'Edit') x.click(); })()")
    best = b.evaluate("document.querySelector('.design .candidate code').textContent")
    b.wait_for(f"document.querySelector('#fsm-string').value === {js(best)}",
               what="the design's best FSM in the editor")
    check(True, "a design's best FSM opens in the editor")
    elites = b.evaluate("document.querySelectorAll('.design .candidate').length")
    check(elites >= 2, f"the design's best and elites are listed ({elites})")
    shot("06-design-best.png")

    # Nothing came from elsewhere than this server, and the page threw nothing.
    origin = url.rstrip("/")
    resources = b.evaluate("performance.getEntriesByType('resource').map(e => e.name)")
    check(all(r.startswith(origin) or r.startswith("data:") for r in resources),
          f"every resource comes from the server ({len(resources)} requests)")
    thrown = [e for e in b.events if e.get("method") == "Runtime.exceptionThrown"]
    check(not thrown, f"no JavaScript exception ({thrown[:1]})")
    print(f"screenshots in {artifacts}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
