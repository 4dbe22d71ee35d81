"""`unstuck view` pages in a real browser, used as a person would (docs/viewer.md).

Headless Chromium (Debian's /usr/bin/chromium, driven by Playwright over the DevTools protocol)
loads each kind of page the CLI writes (a condition's trial, a trace, conditions side by side,
a thinned 10^6-step trial), plays it, seeks by link, by the timeline and by keys, and checks
that the body is drawn where the trial's trace puts it and that the timelines' cursor sits at
the step. Screenshots are kept under the build directory (UNSTUCK_BIN's), in
test-artifacts/viewer/. Without Chromium or Playwright the tests skip, unless
UNSTUCK_REQUIRE_CHROMIUM is set (scripts/test.sh sets it): then they fail.
"""

from __future__ import annotations

import csv
import math
import os
import pathlib
import subprocess
import time

import pytest

from helpers import artifacts_dir, chromium_browser, open_offline_page

REQUIRE = bool(os.environ.get("UNSTUCK_REQUIRE_CHROMIUM"))


def _missing(why: str):
    if REQUIRE:
        pytest.fail(why + " (UNSTUCK_REQUIRE_CHROMIUM is set)")
    pytest.skip(why)


@pytest.fixture(scope="module")
def chromium():
    with chromium_browser(_missing) as browser:
        yield browser


@pytest.fixture(scope="module")
def artifacts(unstuck_bin) -> pathlib.Path:
    return artifacts_dir(unstuck_bin, "viewer")


@pytest.fixture(scope="module")
def pages(unstuck_bin, tmp_path_factory) -> dict:
    """The pages and the traces of their trials, made once with the CLI."""
    d = tmp_path_factory.mktemp("viewer")

    def cli(*args):
        r = subprocess.run([str(unstuck_bin), *map(str, args)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        return r

    out = {"dir": d}
    trial = ["--condition", "stasis+cyclic", "--seed", "1", "--trial", "0"]
    cli("view", *trial, "--out", d / "trial.html")
    cli("run", *trial, "--trace", d / "trial.csv")
    out["trial"], out["trial_csv"] = d / "trial.html", d / "trial.csv"
    # Thinned: 200,000 steps of a looping trial (more than the page's 60,000-sample budget).
    long = ["--condition", "reactive", "--trial", "21", "--max-steps", "200000"]
    cli("view", *long, "--out", d / "thinned.html")
    cli("run", *long, "--trace", d / "thinned.csv")
    out["thinned"], out["thinned_csv"] = d / "thinned.html", d / "thinned.csv"
    cli("view", "--condition", "reactive", "--trial", "21", "--out", d / "million.html")
    out["million"] = d / "million.html"
    names = ["stasis", "stasis+cyclic", "random"]
    cli("view", "--compare", ",".join(names), "--trial", "3", "--max-steps", "8000",
        "--out", d / "compare.html")
    for n in names:
        cli("run", "--condition", n, "--trial", "3", "--starts", "shared", "--max-steps", "8000",
            "--trace", d / f"compare-{n}.csv")
    out["compare"], out["compare_names"] = d / "compare.html", names
    cli("run", "--condition", "stasis", "--seed", "5", "--max-steps", "3000",
        "--trace", d / "recorded.csv")
    cli("view", d / "recorded.csv", "--out", d / "trace.html")
    out["trace"], out["trace_csv"] = d / "trace.html", d / "recorded.csv"
    return out


def read_trace(path) -> list[dict]:
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def open_page(chromium, path, hash_=""):
    """A new page on `path`, with every request but the file itself refused and counted."""
    return open_offline_page(chromium, path, 1280, "#viewer[data-ready='1']", hash_)


def viewer(page, expr):
    return page.evaluate("(() => window.unstuckViewer." + expr + ")()")


def drawn_pixel(page, k=0):
    """The RGB of the arena canvas half a radius to the body's side (its fill, off the heading
    line), read from the canvas as drawn."""
    return page.evaluate(
        """(k) => {
      const v = window.unstuckViewer, d = v.drawn(k), c = document.getElementById('arena-' + k);
      const a = d.heading + Math.PI / 2, r = d.radius_px * 0.5, dpr = c.width / c.clientWidth;
      const x = Math.round((d.canvas_x + Math.cos(a) * r) * dpr);
      const y = Math.round((d.canvas_y + Math.sin(a) * r) * dpr);
      return Array.from(c.getContext('2d').getImageData(x, y, 1, 1).data.slice(0, 3));
    }""",
        k,
    )


def trial_colour(page, k=0):
    hexa = page.evaluate(f"JSON.parse(document.getElementById('replay-data').textContent)"
                         f".trials[{k}].colour")
    return [int(hexa[i:i + 2], 16) for i in (1, 3, 5)]


def check_body_at(page, row, k=0, exact=True):
    s = viewer(page, f"state({k})")
    d = viewer(page, f"drawn({k})")
    assert s["step"] == int(row["step"])
    if exact:
        assert s["exact"], s
        assert s["x"] == row["x"] and s["y"] == row["y"] and s["heading"] == row["heading"]
    # The drawn body is at the state's place, scaled to the canvas, and filled there.
    scale = page.evaluate(f"document.getElementById('arena-{k}').clientWidth") / page.evaluate(
        "JSON.parse(document.getElementById('replay-data').textContent).scenario.width")
    assert d["canvas_x"] == pytest.approx(s["x"] * scale, abs=1e-6)
    assert d["canvas_y"] == pytest.approx(s["y"] * scale, abs=1e-6)
    assert drawn_pixel(page, k) == trial_colour(page, k)


def check_cursor(page, step, k=0):
    """The cursor's x is linear in the step across the timeline, and a dark line is drawn there."""
    first, last = viewer(page, "firstStep"), viewer(page, "lastStep")
    x = viewer(page, f"cursorX({k})")
    x0, x1 = viewer(page, f"stepToX({k}, {first})"), viewer(page, f"stepToX({k}, {last})")
    assert x == pytest.approx(x0 + (step - first) / (last - first) * (x1 - x0), abs=0.01)
    px = page.evaluate(
        """([k, x]) => { const c = document.getElementById('timeline-' + k);
      const dpr = c.width / c.clientWidth;
      return Array.from(c.getContext('2d').getImageData(Math.round(x * dpr), Math.round(60 * dpr),
                                                         1, 1).data.slice(0, 3)); }""",
        [k, x],
    )
    assert max(px) < 80, px


def test_trial_page_draws_the_body_where_the_trace_puts_it(chromium, pages, artifacts):
    rows = read_trace(pages["trial_csv"])
    page = open_page(chromium, pages["trial"], "#step=469")
    assert viewer(page, "step()") == 469  # opened at the link's step
    check_body_at(page, rows[469])
    check_cursor(page, 469)
    page.screenshot(path=artifacts / "trial-step-469.png", full_page=True)
    for step in [0, 1, 1234, 2500, len(rows) - 1]:
        page.evaluate(f"location.hash = '#step={step}'")
        page.wait_for_function(f"window.unstuckViewer.step() === {step}")
        check_body_at(page, rows[step])
        check_cursor(page, step)
    # Patches shrink as they are eaten: patch sizes fall while taste is 1.
    sizes = []
    for step in [0, 300, 400, 469]:
        viewer(page, f"seek({step})")
        sizes.append(sum(p["size"] for p in viewer(page, "patches(0)")))
    assert sizes == sorted(sizes, reverse=True) and sizes[0] > sizes[-1]
    assert page.errors == [] and page.requests == []
    page.close()


def test_play_pause_buttons_speed_and_keys(chromium, pages, artifacts):
    rows = read_trace(pages["trial_csv"])
    last = len(rows) - 1
    page = open_page(chromium, pages["trial"])
    assert viewer(page, "step()") == 0
    page.select_option("#speed", "100")
    started = time.monotonic()
    page.click("#play")
    assert page.get_attribute("#viewer", "data-playing") == "1"
    page.wait_for_function("window.unstuckViewer.step() >= 1000", timeout=20000)
    page.keyboard.press("Space")
    elapsed = time.monotonic() - started
    assert page.get_attribute("#viewer", "data-playing") == "0"
    played = viewer(page, "step()")
    # 100x simulated time at dt 0.1 s is 1,000 steps a second, never more (a slow frame plays
    # at most 0.25 s of it, so a loaded machine plays slower, never faster).
    assert 1000 <= played <= 1000 * elapsed + 1, (played, elapsed)
    page.wait_for_timeout(300)
    assert viewer(page, "step()") == played  # paused
    check_body_at(page, rows[played])
    assert page.evaluate("location.hash") == f"#step={played}"
    assert page.get_attribute("#step-link", "href") == f"#step={played}"
    page.keyboard.press("ArrowRight")
    assert viewer(page, "step()") == played + 1
    page.keyboard.press("Shift+ArrowRight")
    assert viewer(page, "step()") == played + 101
    page.keyboard.press("ArrowLeft")
    assert viewer(page, "step()") == played + 100
    page.keyboard.press("End")
    assert viewer(page, "step()") == last
    check_body_at(page, rows[last])
    assert f"step {last:,} of {last:,}" in page.inner_text("#step-text")
    page.keyboard.press("Home")
    assert viewer(page, "step()") == 0
    page.click("#forward")
    page.click("#forward")
    assert viewer(page, "step()") == 2
    page.click("#back")
    assert viewer(page, "step()") == 1
    page.click("#end")
    assert viewer(page, "step()") == last
    page.click("#home")
    assert viewer(page, "step()") == 0
    speed = viewer(page, "speed()")
    page.keyboard.press("ArrowUp")
    assert viewer(page, "speed()") == speed * 10
    page.keyboard.press("ArrowDown")
    assert viewer(page, "speed()") == speed
    page.select_option("#speed", "10000")
    assert viewer(page, "speed()") == 10000
    page.click("#play")
    page.wait_for_function("window.unstuckViewer.step() === window.unstuckViewer.lastStep",
                           timeout=10000)
    assert page.get_attribute("#viewer", "data-playing") == "0"  # stops at the end
    page.screenshot(path=artifacts / "trial-end.png", full_page=True)
    assert page.errors == []
    page.close()


def test_timeline_click_and_drag_seek(chromium, pages):
    rows = read_trace(pages["trial_csv"])
    page = open_page(chromium, pages["trial"])
    box = page.locator("#timeline-0").bounding_box()
    x0, x1 = viewer(page, "stepToX(0, 0)"), viewer(page, f"stepToX(0, {len(rows) - 1})")
    y = box["y"] + 60
    for frac in [0.25, 0.5, 0.9]:
        page.mouse.click(box["x"] + x0 + frac * (x1 - x0), y)
        step = viewer(page, "step()")
        assert abs(step - frac * (len(rows) - 1)) <= (len(rows) - 1) / (x1 - x0) + 1
        check_body_at(page, rows[step])
        check_cursor(page, step)
    page.mouse.move(box["x"] + x0 + 0.1 * (x1 - x0), y)
    page.mouse.down()
    page.mouse.move(box["x"] + x0 + 0.6 * (x1 - x0), y, steps=8)
    mid = viewer(page, "step()")
    page.mouse.move(box["x"] + x0 + 0.7 * (x1 - x0), y, steps=4)
    page.mouse.up()
    end = viewer(page, "step()")
    assert abs(mid - 0.6 * (len(rows) - 1)) < 40 and abs(end - 0.7 * (len(rows) - 1)) < 40
    # A mark's button seeks to its step.
    meal = page.locator("#marks-0 button[data-kind='meal']").first
    target = int(meal.get_attribute("data-step"))
    meal.click()
    assert viewer(page, "step()") == target
    assert rows[target]["patches_left"] < rows[target - 1]["patches_left"]
    page.close()


def test_drawn_and_cursor_describe_a_seek_before_its_frame(chromium, pages):
    """A click on the timeline seeks at once but draws on the next animation frame. Dispatched
    and read in one script, so no frame can come between, drawn() and cursorX() still describe
    the step that step() returns (a slow frame once left them one seek behind)."""
    rows = read_trace(pages["trial_csv"])
    page = open_page(chromium, pages["trial"])
    for frac in [0.3, 0.8]:
        got = page.evaluate(
            """(frac) => {
          const v = window.unstuckViewer, c = document.getElementById('timeline-0');
          const r = c.getBoundingClientRect(), x0 = v.stepToX(0, v.firstStep);
          const x = r.left + x0 + frac * (v.stepToX(0, v.lastStep) - x0);
          const o = { bubbles: true, clientX: x, clientY: r.top + 60, pointerId: 1 };
          c.dispatchEvent(new PointerEvent('pointerdown', o));
          c.dispatchEvent(new PointerEvent('pointerup', o));
          return { step: v.step(), drawn: v.drawn(0), cursor: v.cursorX(0),
                   at: v.stepToX(0, v.step()), dataStep: document.getElementById('viewer')
                     .getAttribute('data-step') };
        }""", frac)
        row = rows[got["step"]]
        assert abs(got["step"] - frac * (len(rows) - 1)) < 40
        assert got["drawn"]["x"] == row["x"] and got["drawn"]["y"] == row["y"]
        assert got["cursor"] == pytest.approx(got["at"], abs=0.01)
        assert got["dataStep"] == str(got["step"])
    page.close()


def test_thinned_page_exact_at_kept_steps_and_close_between(chromium, pages, artifacts):
    rows = read_trace(pages["thinned_csv"])
    page = open_page(chromium, pages["thinned"])
    kept = viewer(page, "keptSteps(0)")
    assert len(kept) < len(rows) // 2  # thinned
    assert kept[0] == 0 and kept[-1] == len(rows) - 1
    for step in kept[:: max(1, len(kept) // 12)]:
        viewer(page, f"seek({step})")
        check_body_at(page, rows[step])
    # Between kept steps the body is interpolated: off the recorded place by no more than the
    # path the body took between the two kept steps around it.
    for step in [kept[100] + 1, kept[len(kept) // 2] + 1, kept[-20] + 1]:
        if step in kept:
            continue
        viewer(page, f"seek({step})")
        s = viewer(page, "state(0)")
        assert not s["exact"]
        a, b = s["before"], s["after"]
        path = sum(math.dist((rows[k]["x"], rows[k]["y"]), (rows[k + 1]["x"], rows[k + 1]["y"]))
                   for k in range(a, b))
        assert math.dist((s["x"], s["y"]), (rows[step]["x"], rows[step]["y"])) <= path + 1e-9
        check_body_at(page, rows[step], exact=False)
    page.screenshot(path=artifacts / "thinned.png", full_page=True)
    page.close()


def test_million_step_page_plays_and_shows_the_verdict(chromium, pages, artifacts):
    assert pages["million"].stat().st_size < 5_000_000
    page = open_page(chromium, pages["million"])
    assert viewer(page, "lastStep") == 1_000_000
    page.select_option("#speed", "10000")
    started = time.monotonic()
    page.click("#play")
    page.wait_for_function("window.unstuckViewer.step() >= 20000", timeout=20000)
    page.click("#play")
    elapsed = time.monotonic() - started
    # 10,000x at dt 0.1 s: 100,000 steps a second of play, never more.
    assert 20_000 <= viewer(page, "step()") <= 100_000 * elapsed + 1
    page.keyboard.press("End")
    marks = viewer(page, "marks(0)")
    assert marks[-1] == [1_000_000, "verdict", "failure: cycle"]
    assert "failure classifier's verdict" in page.inner_text(".outcome")
    check_cursor(page, 1_000_000)
    page.screenshot(path=artifacts / "million.png", full_page=True)
    assert page.errors == [] and page.requests == []
    page.close()


def test_compare_page_side_by_side_in_sync(chromium, pages, artifacts):
    names = pages["compare_names"]
    traces = [read_trace(pages["dir"] / f"compare-{n}.csv") for n in names]
    page = open_page(chromium, pages["compare"], "#step=0")
    assert viewer(page, "trials") == 3
    for k in range(3):
        check_body_at(page, traces[k][0], k)
    assert traces[0][0]["x"] == traces[1][0]["x"] == traces[2][0]["x"]  # shared start
    viewer(page, "seek(1500)")
    xs = []
    for k in range(3):
        check_body_at(page, traces[k][1500], k)
        xs.append(viewer(page, f"cursorX({k})"))
    assert xs[0] == xs[1] == xs[2]  # one time axis
    # Past a trial's end its body stays at its last step.
    shortest = min(range(3), key=lambda k: len(traces[k]))
    if len(traces[shortest]) - 1 < viewer(page, "lastStep"):
        page.keyboard.press("End")
        check_body_at(page, traces[shortest][-1], shortest)
    page.screenshot(path=artifacts / "compare.png", full_page=True)
    assert page.errors == [] and page.requests == []
    page.close()


def test_trace_page(chromium, pages, artifacts):
    rows = read_trace(pages["trace_csv"])
    page = open_page(chromium, pages["trace"], "#step=2000")
    s = viewer(page, "state(0)")
    assert s["exact"]
    # A trace's page holds its values as floats (as `unstuck render` reads them).
    assert s["x"] == pytest.approx(rows[2000]["x"], rel=1e-6)
    assert s["y"] == pytest.approx(rows[2000]["y"], rel=1e-6)
    check_body_at(page, rows[2000], exact=False)
    check_cursor(page, 2000)
    page.screenshot(path=artifacts / "trace.png", full_page=True)
    assert page.errors == [] and page.requests == []
    page.close()
