"""`unstuck view --live`: the forager simulated in the browser (docs/viewer.md, "The live page").

The page embeds the core compiled to WebAssembly (src/wasm/live_api.cpp). In headless Chromium
(Debian's /usr/bin/chromium driven by Playwright over the DevTools protocol, every request but
the page itself refused) these tests run trials through the page's API and check that each
ends in the bits `unstuck run --trace -` ends in (step, x, y, heading, σ, c, the gate and the
patches left, the doubles compared exactly), with the run cut into calls of uneven lengths; and
they use the page as a person would: pick a condition, change τ_σ, drag a barrier, drop and
remove a patch, play with the keys, and check that each change restarts the run, that a bad
constant is refused with the scenario reader's message, and that after the edits the page and
the `unstuck run` command it prints end in the same bits. Screenshots are kept in
BUILD/test-artifacts/live/.

The CLI must be built with -DUNSTUCK_WASM=ON (Emscripten). Without the module, or without
Chromium or Playwright, the browser tests skip, unless UNSTUCK_REQUIRE_WASM is set (then they
fail); the CLI's refusals are tested either way.
"""

from __future__ import annotations

import math
import os
import pathlib
import re
import shlex
import shutil
import subprocess

import pytest

from helpers import artifacts_dir, chromium_browser, open_offline_page

REQUIRE = bool(os.environ.get("UNSTUCK_REQUIRE_WASM"))


def _missing(why: str):
    if REQUIRE:
        pytest.fail(why + " (UNSTUCK_REQUIRE_WASM is set)")
    pytest.skip(why)


def cli(unstuck_bin, *args):
    return subprocess.run([str(unstuck_bin), *map(str, args)], capture_output=True, text=True)


@pytest.fixture(scope="module")
def live_page(unstuck_bin, tmp_path_factory) -> pathlib.Path:
    d = tmp_path_factory.mktemp("live")
    out = d / "live.html"
    r = cli(unstuck_bin, "view", "--live", "--condition", "stasis+cyclic", "--seed", "1",
            "--trial", "96", "--out", out)
    if r.returncode == 2 and "-DUNSTUCK_WASM=ON" in r.stderr:
        _missing("this unstuck was built without the live page's module (-DUNSTUCK_WASM=ON)")
    assert r.returncode == 0, r.stderr
    assert "live page: " in r.stdout
    return out


@pytest.fixture(scope="module")
def chromium():
    with chromium_browser(_missing) as browser:
        yield browser


@pytest.fixture(scope="module")
def artifacts(unstuck_bin) -> pathlib.Path:
    return artifacts_dir(unstuck_bin, "live")


def open_page(chromium, path):
    return open_offline_page(chromium, path, 1300, "#live[data-ready='1']", timeout=60000)


def live(page, expr):
    return page.evaluate("(() => window.unstuckLive." + expr + ")()")


def last_trace_row(unstuck_bin, args) -> list[str]:
    """The last row of `unstuck run ARGS --trace -`, read as it streams."""
    p = subprocess.Popen([str(unstuck_bin), "run", *map(str, args), "--trace", "-"],
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    last = None
    for line in p.stdout:
        last = line
    assert p.wait() == 0
    return last.strip().split(",")


def same_state(page_text: str, row: list[str]):
    """The page's stateText() against a trace row: the same step and patches left, and the
    same doubles (x, y, heading, σ, c, gate), bit for bit."""
    a = page_text.split(",")
    assert len(a) == 8 and len(row) >= 8
    assert int(a[0]) == int(row[0]), (a, row[:8])
    assert int(a[7]) == int(row[7]), (a, row[:8])
    for name, x, y in zip(["x", "y", "heading", "stasis", "cyclic", "gate"], a[1:7], row[1:7]):
        assert float(x) == float(y), f"{name}: page {x}, unstuck run {y}"


# One of each condition, as scripts/wasm-check.sh runs them (fewer steps, to keep the suite
# short): (condition, seed, trial, steps). Reactive trial 0 pins itself against a barrier, so
# its 10^6 steps take the fixed-point stretches; stasis+cyclic trial 96 finds all food.
TRIALS = [
    ("stasis+cyclic", 1, 96, 1_000_000),
    ("reactive", 1, 0, 1_000_000),
    ("reactive", 1, 21, 60_000),
    ("random", 1, 0, 30_000),
    ("stasis", 1, 4, 30_000),
    ("stasis+noise", 2, 3, 30_000),
    ("stasis+recurrence", 1, 5, 30_000),
    ("progress+recovery", 1, 2, 30_000),
    ("reward-timeout", 1, 7, 30_000),
    ("levy", 3, 1, 30_000),
    ("avoid-past", 1, 1, 30_000),
]


def test_cli_refuses_bad_input(unstuck_bin, tmp_path):
    out = tmp_path / "live.html"
    cases = [
        (["--condition", "nope"], "--condition"),
        (["--compare", "stasis,random"], "--live"),
        (["--set", "detectors.gate.tau_sigma=2"], "--set detectors.gate.tau_sigma=2"),
        (["--starts", "sideways"], "--starts"),
    ]
    for args, named in cases:
        r = cli(unstuck_bin, "view", "--live", *args, "--out", out)
        assert r.returncode == 2, (args, r.stderr)
        assert named in r.stderr, (args, r.stderr)
        assert not out.exists()
    r = cli(unstuck_bin, "view", "--live", "--out", tmp_path / "live.txt")
    assert r.returncode == 2 and "--out" in r.stderr
    r = cli(unstuck_bin, "view", "--live", "--out", tmp_path / "missing" / "live.html")
    assert r.returncode == 2 and "--out" in r.stderr


def test_page_is_self_contained(live_page):
    html = live_page.read_text()
    assert "createUnstuckLive" in html and "data:application/octet-stream;base64," in html
    assert "<script src" not in html and "fetch(" not in html.split("createUnstuckLive")[-1]


def test_final_state_equals_unstuck_run_bit_for_bit(chromium, live_page, unstuck_bin):
    page = open_page(chromium, live_page)
    for condition, seed, trial, steps in TRIALS:
        assert live(page, f"configure({{condition: '{condition}', seed: '{seed}', "
                          f"trial: {trial}, maxSteps: {steps}}})"), live(page, "error()")
        # Uneven calls: the state's bits must not depend on how the run is cut.
        live(page, f"run({steps}, 9973)")
        text = live(page, "stateText()")
        row = last_trace_row(unstuck_bin, ["--condition", condition, "--seed", seed,
                                           "--trial", trial, "--max-steps", steps])
        same_state(text, row)
    assert page.errors == [] and page.requests == []
    page.close()


def test_scenario_file_and_settings_give_unstuck_runs_bits(chromium, live_page, unstuck_bin,
                                                           tmp_path):
    """A page from --scenario FILE (a maze arena) and --set: the page reads the scenario's text
    and applies the settings with the CLI's reader, and its trials end as `unstuck run`'s with
    the same flags."""
    arena = tmp_path / "maze.toml"
    r = cli(unstuck_bin, "arena", "--family", "maze", "--seed", "3", "--write", arena)
    assert r.returncode == 0, r.stderr
    flags = ["--scenario", arena, "--set", "detectors.gate.tau_sigma=0.35",
             "--set", "body.k_v=9.1"]
    out = tmp_path / "maze.html"
    r = cli(unstuck_bin, "view", "--live", "--condition", "levy", "--trial", "4", *flags,
            "--out", out)
    assert r.returncode == 0, r.stderr
    page = open_page(chromium, out)
    assert live(page, "scenario()")["tau_sigma"] == 0.35
    for condition, trial, steps in [("levy", 4, 30_000), ("stasis+cyclic", 2, 30_000)]:
        assert live(page, f"configure({{condition: '{condition}', trial: {trial}, "
                          f"maxSteps: {steps}}})"), live(page, "error()")
        live(page, f"run({steps}, 4099)")
        row = last_trace_row(unstuck_bin, ["--condition", condition, "--trial", trial, *flags,
                                           "--max-steps", steps])
        same_state(live(page, "stateText()"), row)
    words = shlex.split(live(page, "command()"))
    assert "--scenario" in words and "body.k_v=9.1" in words
    assert page.errors == [] and page.requests == []
    page.close()


def test_decoys_stay_decoys_through_an_edit(chromium, unstuck_bin, tmp_path):
    """A decoys-family arena: the page's scenario marks the decoys its file declares, with each
    patch's radius; taking a patch away writes the whole list back with the decoys still
    decoys, and the edited trial ends as `unstuck run` with the page's command."""
    arena = tmp_path / "decoys.toml"
    r = cli(unstuck_bin, "arena", "--family", "decoys", "--seed", "2", "--write", arena)
    assert r.returncode == 0, r.stderr
    declared = arena.read_text().count("decoy = true")
    assert declared > 0
    out = tmp_path / "decoys.html"
    r = cli(unstuck_bin, "view", "--live", "--condition", "stasis+cyclic", "--scenario", arena,
            "--out", out)
    assert r.returncode == 0, r.stderr
    page = open_page(chromium, out)
    scenario = live(page, "scenario()")
    patches = scenario["patches"]
    assert sum(len(q) == 5 and q[4] == 1 for q in patches) == declared
    per_sqrt_size = float(re.search(r"^radius_per_sqrt_size = ([0-9.]+)", arena.read_text(),
                                    re.M).group(1))
    for q in patches:
        assert q[3] == pytest.approx(per_sqrt_size * math.sqrt(q[2]))

    # Shift-click the centre of the food patch farthest from any barrier: it is taken away.
    def clearance(q):
        return min(segment_distance(q[:2], b) for b in scenario["barriers"])
    food = max((q for q in patches if len(q) == 4), key=clearance)
    restarts = live(page, "restarts()")
    page.keyboard.down("Shift")
    page.mouse.click(*arena_point(page, food[0], food[1]))
    page.keyboard.up("Shift")
    page.wait_for_function(f"window.unstuckLive.restarts() === {restarts + 1}")
    after = live(page, "scenario()")["patches"]
    assert len(after) == len(patches) - 1 and food not in after
    assert sum(len(q) == 5 and q[4] == 1 for q in after) == declared
    setting = next(s for s in live(page, "settings()") if s.startswith("arena.patches="))
    assert setting.count("decoy = true") == declared

    steps = 20000
    live(page, f"configure({{maxSteps: {steps}}})")
    live(page, f"run({steps}, 4099)")
    words = shlex.split(live(page, "command()"))
    assert words[:2] == ["unstuck", "run"]
    same_state(live(page, "stateText()"), last_trace_row(unstuck_bin, words[2:]))
    assert page.errors == [] and page.requests == []
    page.close()


def segment_distance(p, b):
    dx, dy = b[2] - b[0], b[3] - b[1]
    t = max(0.0, min(1.0, ((p[0] - b[0]) * dx + (p[1] - b[1]) * dy) / (dx * dx + dy * dy)))
    return math.hypot(p[0] - b[0] - t * dx, p[1] - b[1] - t * dy)


def canvas_box(page, selector):
    return page.locator(selector).bounding_box()


def arena_point(page, x, y):
    box = canvas_box(page, "#arena")
    cx, cy = page.evaluate(f"window.unstuckLive.toCanvas({x}, {y})")
    return box["x"] + cx, box["y"] + cy


def body_pixel(page):
    """The arena's pixel half a radius behind the body's centre (away from the heading line
    drawn from the centre forwards)."""
    return page.evaluate("""(() => {
        const b = window.unstuckLive.body(), c = document.getElementById('arena');
        const x = b[0] - 0.5 * b[2] * Math.cos(b[3]), y = b[1] + 0.5 * b[2] * Math.sin(b[3]);
        return Array.from(c.getContext('2d').getImageData(Math.round(x), Math.round(y),
                                                           1, 1).data);
    })()""")


def test_controls_restart_the_run_and_edits_match_unstuck_run(chromium, live_page, unstuck_bin,
                                                              artifacts):
    page = open_page(chromium, live_page)
    assert live(page, "state()")["step"] == 0
    assert page.input_value("#condition") == "stasis+cyclic"
    assert page.input_value("#trial") == "96"
    page.screenshot(path=artifacts / "live-start.png", full_page=True)

    # Play with the button, then the keys: the run goes on, the trail and timelines grow.
    page.select_option("#speed", "100")
    page.click("#play")
    page.wait_for_function("window.unstuckLive.state().step >= 1000", timeout=30000)
    page.click("#play")  # pause
    assert not live(page, "playing()")
    s = live(page, "state()")["step"]
    page.keyboard.press("ArrowRight")
    assert live(page, "state()")["step"] == s + 1
    page.keyboard.press("Space")
    page.wait_for_function(f"window.unstuckLive.state().step > {s + 200}", timeout=30000)
    page.keyboard.press("Space")
    assert live(page, "trailLength()") > 100 and live(page, "timelinePoints()") > 100
    # The body is drawn in its condition's colour (stasis+cyclic's) where the state puts it.
    colour = next(c["colour"] for c in live(page, "conditions()") if c["name"] == "stasis+cyclic")
    rgb = [int(colour[i:i + 2], 16) for i in (1, 3, 5)]
    px = body_pixel(page)
    assert all(abs(a - b) <= 2 for a, b in zip(px[:3], rgb)), (px, rgb)
    page.screenshot(path=artifacts / "live-played.png", full_page=True)

    # τ_σ: the run restarts from step 0 with the new constant in the model.
    restarts = live(page, "restarts()")
    page.fill("#tau_sigma", "0.3")
    page.press("#tau_sigma", "Enter")
    page.wait_for_function(f"window.unstuckLive.restarts() === {restarts + 1}")
    assert live(page, "state()")["step"] == 0
    assert live(page, "scenario()")["tau_sigma"] == 0.3
    assert "detectors.gate.tau_sigma=0.3" in live(page, "settings()")
    # A value the scenario reader refuses: its message, and the run as it was.
    page.fill("#tau_sigma", "5")
    page.press("#tau_sigma", "Enter")
    page.wait_for_function("window.unstuckLive.error() !== ''")
    assert "detectors.gate.tau_sigma" in live(page, "error()")
    assert live(page, "restarts()") == restarts + 1
    assert live(page, "scenario()")["tau_sigma"] == 0.3
    assert page.input_value("#tau_sigma") == "0.3"
    page.fill("#seed", "12x")
    page.press("#seed", "Enter")
    page.wait_for_function("window.unstuckLive.error().startsWith('--seed')")
    assert live(page, "restarts()") == restarts + 1 and page.input_value("#seed") == "1"

    # Another condition from the picker; its strategy time becomes editable.
    page.select_option("#condition", "reward-timeout")
    assert live(page, "restarts()") == restarts + 2
    assert not page.locator("#strategy_time").is_disabled()
    page.fill("#strategy_time", "15")
    page.press("#strategy_time", "Enter")
    page.wait_for_function(f"window.unstuckLive.restarts() === {restarts + 3}")
    assert live(page, "scenario()")["strategy_time"]["reward-timeout"] == 15

    # Drag barrier 1's lower end (80, 30) to (70, 35): the model's barrier moves.
    before = live(page, "scenario()")["barriers"]
    x0, y0 = arena_point(page, before[1][2], before[1][3])
    x1, y1 = arena_point(page, 70, 35)
    page.mouse.move(x0, y0)
    page.mouse.down()
    page.mouse.move(x1, y1, steps=10)
    page.mouse.up()
    page.wait_for_function(f"window.unstuckLive.restarts() === {restarts + 4}")
    after = live(page, "scenario()")["barriers"]
    assert after[0] == before[0] and after[2] == before[2]
    assert after[1][:2] == before[1][:2]
    assert abs(after[1][2] - 70) < 0.6 and abs(after[1][3] - 35) < 0.6, after[1]
    assert any(s.startswith("arena.barriers[1].to=") for s in live(page, "settings()"))

    # Click an empty spot: a patch of size 1 is dropped there; shift-click takes it away again.
    n = len(live(page, "scenario()")["patches"])
    page.mouse.click(*arena_point(page, 60, 45))
    page.wait_for_function(f"window.unstuckLive.restarts() === {restarts + 5}")
    patches = live(page, "scenario()")["patches"]
    assert len(patches) == n + 1
    assert abs(patches[-1][0] - 60) < 0.6 and abs(patches[-1][1] - 45) < 0.6
    assert len(live(page, "patches()")) == n + 1
    page.keyboard.down("Shift")
    page.mouse.click(*arena_point(page, 60, 45))
    page.keyboard.up("Shift")
    page.wait_for_function(f"window.unstuckLive.restarts() === {restarts + 6}")
    assert len(live(page, "scenario()")["patches"]) == n
    page.mouse.click(*arena_point(page, 50, 80))
    page.wait_for_function(f"window.unstuckLive.restarts() === {restarts + 7}")
    assert len(live(page, "scenario()")["patches"]) == n + 1

    # Run the edited trial and check it against the command the page prints.
    steps = 20000
    live(page, f"configure({{maxSteps: {steps}}})")
    page.select_option("#speed", "10000")
    page.click("#play")
    page.wait_for_function(f"window.unstuckLive.state().step >= {steps} || "
                           "window.unstuckLive.state().done", timeout=60000)
    page.wait_for_function("!window.unstuckLive.playing()")
    page.screenshot(path=artifacts / "live-edited.png", full_page=True)
    command = page.text_content("#command")
    assert command == live(page, "command()")
    words = shlex.split(command)
    assert words[:2] == ["unstuck", "run"]
    same_state(live(page, "stateText()"), last_trace_row(unstuck_bin, words[2:]))
    assert page.errors == [] and page.requests == []
    page.close()


FIREFOX_TRIALS = [
    ("stasis+cyclic", 1, 96, 1_000_000),
    ("random", 1, 0, 30_000),
    ("reward-timeout", 1, 7, 30_000),
]


def test_firefox_final_state_equals_unstuck_run(live_page, unstuck_bin, tmp_path):
    """Firefox ESR (Debian's firefox-esr, headless; Playwright cannot drive it, it needs its own
    patched Firefox) opens the page with a #...&steps=N link, which runs the trial at load and
    writes its state with window.dump (enabled in a fresh profile) to standard output."""
    import signal
    import urllib.parse

    exe = shutil.which("firefox-esr") or shutil.which("firefox")
    if not exe:
        pytest.skip("no firefox-esr on PATH (apt-get install firefox-esr)")
    profile = tmp_path / "profile"
    profile.mkdir()
    (profile / "user.js").write_text('user_pref("browser.dom.window.dump.enabled", true);\n')
    for condition, seed, trial, steps in FIREFOX_TRIALS:
        url = (live_page.as_uri() + "#" + urllib.parse.urlencode(
            {"condition": condition, "seed": seed, "trial": trial, "steps": steps}))
        p = subprocess.Popen([exe, "--headless", "--no-remote", "--profile", str(profile), url],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             start_new_session=True)
        text = None
        try:
            for line in p.stdout:
                if line.startswith(b"unstuck-live-state: "):
                    text = line.decode().split(": ", 1)[1].strip()
                    break
        finally:
            os.killpg(p.pid, signal.SIGTERM)
            p.wait(timeout=30)
        assert text is not None, f"Firefox gave no state for {condition}"
        row = last_trace_row(unstuck_bin, ["--condition", condition, "--seed", seed,
                                           "--trial", trial, "--max-steps", steps])
        same_state(text, row)
