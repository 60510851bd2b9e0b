#!/usr/bin/python3
"""armtune serve in a real headless browser (Debian's chromium, driven by
chromedriver through python3-selenium), and its security rules over plain
HTTP.

  browser_test.py ARMTUNE WORKDIR [--screenshot FILE] [--bench N]

Browser: loads the page, moves a slider with the keyboard as a user would,
reads the metrics the page shows and checks them against `armtune simulate
--json` of the same gains to the printed precision (6 significant digits).
Security: a request without the token, with a wrong token, a foreign Host,
a foreign Origin, an oversized body, a path outside the page's files, and
1000 connections held open at once: each refused or served, and the server
keeps serving. Ctrl-C (SIGINT) ends the server within seconds.
Pareto: loads the committed set-2 front, clicks a point in the scatter and
checks its gains and metrics load; runs a small front from the page and
checks the saved front.json equals `armtune pareto` with the same settings.
Compare: the page's table for the tuned gains equals `armtune compare --json`
with the saved report. Export: the page's file equals `armtune export`.
With --bench N it measures, in the browser, the time from a slider change to
the redrawn charts over N changes and prints the median (no bound asserted).
"""
import json
import os
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import time
import urllib.error
import urllib.request

import serve_page

ARMTUNE = sys.argv[1]
WORK = sys.argv[2]
SCREENSHOT = sys.argv[sys.argv.index("--screenshot") + 1] if "--screenshot" in sys.argv else None
BENCH = int(sys.argv[sys.argv.index("--bench") + 1]) if "--bench" in sys.argv else 0
PROBLEM = sys.argv[sys.argv.index("--problem") + 1] if "--problem" in sys.argv else None
SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
os.makedirs(WORK, exist_ok=True)
failures = []
PROBLEM_ARGS = ["--problem", PROBLEM] if PROBLEM else ["--set", "2"]


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def start_server():
    return serve_page.start_server(ARMTUNE, WORK, PROBLEM_ARGS)


def http(url, data=None, headers=None):
    req = urllib.request.Request(url, data=data, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def security(url):
    base, token = url.split("/?token=")
    port = base.rsplit(":", 1)[1]
    check(http(base + "/")[0] == 403, "no token: 403")
    check(http(base + "/?token=" + "0" * len(token))[0] == 403, "a wrong token: 403")
    check(http(url, headers={"Host": "attacker.example:" + port})[0] == 403, "a foreign Host (DNS rebinding): 403")
    check(http(url, headers={"Origin": "http://attacker.example"})[0] == 403, "a foreign Origin: 403")
    # One tune at a time: a second start is refused while the first runs; stop ends it.
    post = lambda path, body: http(base + path + "?token=" + token, data=json.dumps(body).encode(),
                                   headers={"Content-Type": "application/json"})
    check(post("/api/tune/start", {"controller": "pid-smc", "max_evals": 100000})[0] == 200, "a tune starts")
    status, body = post("/api/tune/start", {"controller": "pid-smc", "max_evals": 50})
    check(status == 409 and b"at a time" in body, f"a second tune is refused: {status} {body[:80]}")
    status, body = post("/api/pareto/start", {"controller": "pid-smc", "pop": 8, "gens": 2})
    check(status == 409 and b"at a time" in body, f"a Pareto search beside the tune is refused: {status} {body[:80]}")
    post("/api/tune/stop", {})
    for _ in range(200):
        s = json.loads(http(base + "/api/tune/events?token=" + token)[1].decode().strip().split("data: ")[-1])
        if s["done"]:
            break
        time.sleep(0.1)
    check(s["done"] and s["result"]["interrupted"], "stop ends the tune with its best so far, marked interrupted")
    status, _ = http(base + "/api/simulate?token=" + token, data=b"x" * 200000,
                     headers={"Content-Type": "application/json"})
    check(status == 413, f"a 200 kB body: 413 (got {status})")
    for path in ["/../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/share/armtune/problems/set2.toml", "/index.html/.."]:
        status, body = http(base + path + ("&" if "?" in path else "?") + "token=" + token)
        check(status == 404 and b"root:" not in body, f"{path}: 404 (got {status})")
    # The page names fronts by their folder; a path is not a name.
    for name in ["../../../etc/passwd", "/etc/passwd", "pareto-pid-smc/../../..", "pareto-pid-smc/front.json"]:
        status, body = post("/api/pareto/load", {"name": name})
        check(status == 400 and b"no front named" in body, f"a front named {name!r}: 400 (got {status})")
    status, body = post("/api/export", {"format": "yaml"})
    check(status == 400 and b"save the tune" in body, f"an export before a saved report: 400 saying why (got {status})")
    status, body = post("/api/pareto/start", {"controller": "pid-smc", "objectives": ["ise", "ise"]})
    check(status == 400 and b"named twice" in body, f"a Pareto search with an objective twice: the CLI's rule (got {status} {body[:80]})")
    status, body = http(base + "/api/simulate?token=" + token, data=b'{"controller":"pid","x":[1]}',
                        headers={"Content-Type": "application/json"})
    check(status == 400 and b"entries" in body, "a gain vector of the wrong length: 400 saying why")
    # 1000 connections held open at once, then an ordinary request.
    socks = []
    for _ in range(1000):
        try:
            s = socket.create_connection(("127.0.0.1", int(port)), timeout=5)
            s.send(b"GET /api/problem?token=" + token.encode() + b" HTTP/1.1\r\nHost: 127.0.0.1:" + port.encode() + b"\r\n")
            socks.append(s)
        except OSError:
            break
    check(len(socks) >= 900, f"{len(socks)} connections opened")
    for s in socks:
        s.close()
    time.sleep(0.5)
    status, body = http(base + "/api/problem?token=" + token)
    check(status == 200 and b"controllers" in body, "after 1000 connections the server still serves")


def browser(url):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select

    driver = serve_page.chromium(WORK)
    try:
        wait = serve_page.open_page(driver, url)
        check(driver.execute_script("return document.cookie") == "", "the token cookie is HttpOnly")
        controller = driver.execute_script("return window.armtune.controller")
        names = driver.execute_script("return window.armtune.problem.controllers.find(c => c.controller === window.armtune.controller).names")
        slider = driver.find_element(By.ID, "slider-" + names[0])
        before = driver.execute_script("return window.armtune.responses")
        slider.click()
        for _ in range(40):
            slider.send_keys(Keys.ARROW_RIGHT)
        wait.until(lambda d: d.execute_script(
            "return window.armtune.responses > arguments[0] && !window.armtune.pending && !window.armtune.again", before))
        gains = driver.execute_script("return window.armtune.last.gains")
        shown = {}
        for row in driver.find_elements(By.CSS_SELECTOR, "#metrics tbody tr"):
            cells = row.find_elements(By.TAG_NAME, "td")
            shown[cells[0].text] = cells[1].text
        check(len(shown) >= 5, f"the page shows {len(shown)} metrics")
        with open(os.path.join(WORK, "page-gains.json"), "w") as f:
            json.dump(gains, f)
        args = [ARMTUNE, "simulate", "--controller", controller, "--gains", "page-gains.json", "--json", "--no-figures",
                "--out", "sim"] + (["--problem", PROBLEM] if PROBLEM else ["--set", "2"])
        cli = json.loads(subprocess.run(args, cwd=WORK, capture_output=True, text=True, check=True).stdout)
        for key, text in shown.items():
            v = cli["metrics"][key]
            check(same_printed(text, v), f"{key}: page {text} = simulate --json {v}")
        check(set(shown) == set(cli["metrics"]), "the page shows every metric simulate --json prints")
        # A 200-evaluation tune started from the page: progress streamed, the
        # result the CLI's tune with the same seed, loaded into the sliders,
        # saved as a report folder that verify accepts.
        max_evals = driver.find_element(By.ID, "max-evals")
        max_evals.clear()
        max_evals.send_keys("200")
        driver.find_element(By.ID, "seed").send_keys("7")
        driver.find_element(By.ID, "tune").click()
        wait_for(driver, wait, "window.armtune.tuneResult !== null", "tune-status")
        result = driver.execute_script("return window.armtune.tuneResult")
        status = driver.find_element(By.ID, "tune-status").text
        check("evaluations" in status, f"the page shows the tune's progress and end: '{status}'")
        args = [ARMTUNE, "tune", "--controller", controller, "--max-evals", "200", "--seed", "7", "--json", "--out", "cli-tune"] + \
               (["--problem", PROBLEM] if PROBLEM else ["--set", "2"])
        cli_tune = json.loads(subprocess.run(args, cwd=WORK, capture_output=True, text=True, check=True).stdout)
        check(result["gains"] == cli_tune["gains"]["tuned"], "the page's tuned gains equal armtune tune --max-evals 200 --seed 7")
        check(result["evaluations"] == cli_tune["evaluations"], f"{result['evaluations']} evaluations, as the CLI's")
        wait.until(lambda d: d.execute_script("return window.armtune.last.gains") == result["gains"])
        check(True, "the tuned gains are loaded and simulated")
        driver.find_element(By.ID, "save").click()
        wait_for(driver, wait, "window.armtune.saved !== null", "tune-status")
        folder = driver.execute_script("return window.armtune.saved")
        v = subprocess.run([ARMTUNE, "verify", os.path.join(folder, "report.json")], cwd=WORK, capture_output=True, text=True)
        check(v.returncode == 0, f"armtune verify accepts the saved {folder}/report.json: {v.stdout.strip()[:200]}")
        export_compare(driver, wait, folder)
        if not PROBLEM:
            pareto(driver, wait, controller)
            pareto_run(driver, wait, controller)
        if SCREENSHOT:  # the whole page, with the committed front, a point of it loaded, and its compare
            if not PROBLEM:
                Select(driver.find_element(By.ID, "fronts")).select_by_value("pareto-" + controller)
                driver.execute_script("window.armtune.front = null")
                driver.find_element(By.ID, "load-front").click()
                wait.until(lambda d: d.execute_script("return window.armtune.front !== null"))
                driver.execute_script("return window.armtune.loadPoint(Math.floor(window.armtune.front.points.length / 4))")
                wait.until(lambda d: d.execute_script("return window.armtune.selectedPoint !== null && !window.armtune.pending"))
            driver.execute_script("window.armtune.compare = null")
            driver.find_element(By.ID, "compare-run").click()
            wait.until(lambda d: d.execute_script("return window.armtune.compare !== null"))
            height = driver.execute_script("return document.documentElement.scrollHeight")
            driver.set_window_size(1500, height + 140)
            driver.execute_script("window.scrollTo(0, 0)")
            time.sleep(0.5)
            driver.save_screenshot(SCREENSHOT)
            print("screenshot:", SCREENSHOT)
        if BENCH:
            ms = serve_page.slider_latencies(driver, wait, BENCH)
            print(f"latency from a slider change to the redrawn charts: median {statistics.median(ms):.1f} ms over "
                  f"{len(ms)} changes (min {min(ms):.1f}, max {max(ms):.1f})")
    finally:
        driver.quit()


def wait_for(driver, wait, condition, status_id):
    """Waits until the page's JavaScript `condition` holds; on a timeout prints
    the page's status line `status_id` and the browser's log, then fails."""
    from selenium.webdriver.common.by import By
    try:
        wait.until(lambda d: d.execute_script("return " + condition))
    except Exception:
        print(f"{status_id} on the page:", driver.find_element(By.ID, status_id).text)
        for entry in driver.get_log("browser"):
            print("browser:", entry)
        raise


def same_printed(text, v):
    """The page's text (6 significant digits, per-joint values space-separated) shows v."""
    if isinstance(v, list):
        parts = text.split(" ")
        return len(parts) == len(v) and all(same_printed(p, x) for p, x in zip(parts, v))
    return text == "-" if v is None else text != "-" and float(text) == float(f"{v:.6g}")


def export_compare(driver, wait, folder):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select
    # Export: the file the page writes beside the saved report is armtune export's output.
    Select(driver.find_element(By.ID, "export-format")).select_by_value("yaml")
    driver.find_element(By.ID, "export").click()
    wait.until(lambda d: d.execute_script("return window.armtune.exported !== null"))
    exported = driver.execute_script("return window.armtune.exported")
    cli = subprocess.run([ARMTUNE, "export", os.path.join(folder, "report.json"), "--format", "yaml"], cwd=WORK,
                         capture_output=True, text=True, check=True).stdout
    with open(os.path.join(WORK, exported["file"])) as f:
        check(f.read() == cli, f"the page's {exported['file']} equals armtune export --format yaml")
    # The export left the report folder as armtune wrote it: saving it again works.
    driver.execute_script("window.armtune.saved = null")
    driver.find_element(By.ID, "save").click()
    wait.until(lambda d: d.execute_script("return window.armtune.saved !== null") or
               d.find_element(By.ID, "tune-status").text.startswith("error"))
    check(driver.execute_script("return window.armtune.saved") == folder,
          f"the report folder saves again after an export: {driver.find_element(By.ID, 'tune-status').text[:120]}")
    # A format the report cannot be exported to: the CLI's message on the page.
    controller = driver.execute_script("return window.armtune.controller")
    if controller == "pid-smc":
        Select(driver.find_element(By.ID, "export-format")).select_by_value("ros2_control")
        driver.find_element(By.ID, "export").click()
        wait.until(lambda d: d.find_element(By.ID, "export-status").text.startswith("error"))
        err = subprocess.run([ARMTUNE, "export", os.path.join(folder, "report.json"), "--format", "ros2_control"], cwd=WORK,
                             capture_output=True, text=True)
        shown = driver.find_element(By.ID, "export-status").text
        check(err.returncode == 2 and err.stderr.strip().split("\n")[-1].replace("armtune: ", "") in shown,
              f"a refused export shows the CLI's reason: '{shown[:100]}'")
    # Compare: the page's table for the loaded (tuned) gains equals compare --json with the saved report.
    driver.find_element(By.ID, "compare-run").click()
    wait.until(lambda d: d.execute_script("return window.armtune.compare !== null"))
    cli = json.loads(subprocess.run([ARMTUNE, "compare", "--tuned", os.path.join(folder, "report.json"), "--json",
                                     "--no-figures", "--out", "cli-compare"] + PROBLEM_ARGS,
                                    cwd=WORK, capture_output=True, text=True, check=True).stdout)
    page = driver.execute_script("return window.armtune.compare")
    check([r["gains"] for r in page["rows"]] == [r["gains"] for r in cli["rows"]],
          "the page compares the reference gains and the tuned ones, as compare --tuned does")
    checked = 0
    scenario = None
    for row in driver.find_elements(By.CSS_SELECTOR, "#compare tbody tr"):
        cells = [c.text for c in row.find_elements(By.TAG_NAME, "td")]
        scenario = row.get_attribute("data-scenario")
        metric = row.get_attribute("data-metric")
        s = next(x for x in cli["scenarios"] if x["name"] == scenario)
        for k, result in enumerate(s["results"]):
            if metric == "settled share":
                v = result["settled_share"]
            elif s["monte_carlo"]:
                v = result["median"][metric.replace(" (median)", "")]
            else:
                v = result["metrics"][metric] if result["ok"] else None
            ok = same_printed(cells[2 + k], v)
            checked += 1
            if not ok:
                check(False, f"compare {scenario} {metric} row {k}: page {cells[2 + k]} = compare --json {v}")
    check(checked >= 40 and len({x["name"] for x in cli["scenarios"]}) >= 5,
          f"the page's compare table: {checked} values over {len(cli['scenarios'])} scenarios = compare --json")


def pareto_run(driver, wait, controller):
    from selenium.webdriver.common.by import By
    # A small front run from the page, saved: front.json as armtune pareto writes it.
    for box, value in [("pareto-pop", "8"), ("pareto-gens", "3"), ("pareto-objectives", "ise, settling_time")]:
        e = driver.find_element(By.ID, box)
        e.clear()
        e.send_keys(value)
    driver.execute_script("window.armtune.front = null")
    driver.find_element(By.ID, "run-front").click()
    wait.until(lambda d: d.execute_script("return window.armtune.front !== null"))
    check(driver.execute_script("return window.armtune.front.points.length") > 0, "a front run from the page is drawn")
    wait.until(lambda d: d.find_element(By.ID, "save-front").is_enabled())
    driver.find_element(By.ID, "save-front").click()
    wait_for(driver, wait, "window.armtune.frontSaved !== null", "front-status")
    saved = driver.execute_script("return window.armtune.frontSaved")
    check(saved.endswith("pareto-" + controller + "-ise-settling_time"), f"saved in the folder armtune pareto names: {saved}")
    subprocess.run([ARMTUNE, "pareto", "--controller", controller, "--pop", "8", "--gens", "3", "--objectives",
                    "ise,settling_time", "--out",
                    "cli-pareto"] + PROBLEM_ARGS, cwd=WORK, capture_output=True, text=True, check=True)
    with open(os.path.join(WORK, saved, "front.json")) as a, open(os.path.join(WORK, "cli-pareto", "front.json")) as b:
        page_front, cli_front = json.load(a), json.load(b)
    check(page_front == cli_front, f"the page's saved {saved}/front.json equals armtune pareto --pop 8 --gens 3's")
    with open(os.path.join(WORK, saved, "pareto.md")) as a, open(os.path.join(WORK, "cli-pareto", "pareto.md")) as b:
        strip = lambda t: [l for l in t.splitlines() if "wall" not in l and " s " not in l]
        check(strip(a.read()) == strip(b.read()), "and its pareto.md equals the CLI's but for wall times")


def pareto(driver, wait, controller):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select
    # The committed front, listed from the problem's output folder and loaded.
    Select(driver.find_element(By.ID, "fronts")).select_by_value("pareto-" + controller)
    driver.find_element(By.ID, "load-front").click()
    wait.until(lambda d: d.execute_script("return window.armtune.front !== null"))
    front = driver.execute_script("return window.armtune.front")
    with open(os.path.join(SOURCE, "results/set2/pareto-" + controller, "front.json")) as f:
        committed = json.load(f)
    check(len(front["points"]) == len(committed["front"]) and front["knee"] == committed["knee"],
          f"the page loads the committed front: {len(front['points'])} points, knee {front['knee']}")
    # Click a point of the scatter where the chart drew it.
    k = len(front["points"]) // 4
    canvas = driver.find_element(By.ID, "front")
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", canvas)
    time.sleep(0.3)
    x, y, w, h = driver.execute_script(
        "const c = window.armtune.frontChart, p = c.getDatasetMeta(0).data[arguments[0]];"
        "const r = c.canvas.getBoundingClientRect(); return [p.x, p.y, r.width, r.height];", k)
    ActionChains(driver).move_to_element_with_offset(canvas, int(round(x - w / 2)), int(round(y - h / 2))).click().perform()
    wait.until(lambda d: d.execute_script("return window.armtune.selectedPoint !== null"))
    picked = driver.execute_script("return window.armtune.selectedPoint")
    point = committed["front"][picked]
    check(abs(picked - k) <= 2, f"the click picked point {picked} (aimed at {k})")
    wait.until(lambda d: d.execute_script("return window.armtune.last.gains") == point["gains"])
    check(True, "the clicked point's exact gains are loaded and simulated")
    shown = {}
    for row in driver.find_elements(By.CSS_SELECTOR, "#metrics tbody tr"):
        cells = row.find_elements(By.TAG_NAME, "td")
        shown[cells[0].text] = cells[1].text
    bad = [m for m, text in shown.items() if m in point["metrics"] and not same_printed(text, point["metrics"][m])]
    check(not bad and len(shown) >= 5, f"the page's metrics for the point equal front.json's ({len(shown)} metrics; differ: {bad})")
    names = driver.execute_script("return window.armtune.problem.controllers.find(c => c.controller === arguments[0]).names",
                                  controller)
    fields = [driver.find_element(By.ID, "value-" + n).get_attribute("value") for n in names]
    # Names as the page shows them: Kp1, Kd2, Ksal, sigma (a vector's entry by its joint's number).
    def gain_of(name):
        stem = name.rstrip("0123456789")
        v = point["gains"][{"ksal": "k_sal"}.get(stem.lower(), stem.lower())]
        return v[int(name[len(stem):]) - 1] if isinstance(v, list) else v
    flat = [gain_of(n) for n in names]
    check(len(fields) == len(flat) and all(float(a) == float(f"{b:.6g}") for a, b in zip(fields, flat)),
          f"the sliders' fields show the point's gains: {fields}")


def main():
    # The test's own folder: its output folders start empty on every run.
    shutil.rmtree(os.path.join(WORK, "results"), ignore_errors=True)
    if not PROBLEM:  # the committed front the page lists and loads
        dest = os.path.join(WORK, "results/set2/pareto-pid-smc")
        shutil.rmtree(dest, ignore_errors=True)
        shutil.copytree(os.path.join(SOURCE, "results/set2/pareto-pid-smc"), dest)
    proc, url = start_server()
    try:
        security(url)
        browser(url)
        # Ctrl-C: the server stops.
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        try:
            code = proc.wait(timeout=20)
            check(code == 0, f"Ctrl-C stopped the server in {time.monotonic() - t0:.2f} s, exit status {code} "
                             "(it was not killed earlier, e.g. by SIGPIPE from a closed connection)")
        except subprocess.TimeoutExpired:
            check(False, "Ctrl-C stopped the server within 20 s")
    finally:
        if proc.poll() is None:
            proc.kill()
    # Ctrl-C during a tune: the tune stops, the server ends, and the output
    # folders are as they were (the page writes a report only when saved).
    def listing():
        return sorted(os.path.join(r, f) for r, _, fs in os.walk(os.path.join(WORK, "results")) for f in fs)
    before = listing()
    proc, url = start_server()
    base, token = url.split("/?token=")
    http(base + "/api/tune/start?token=" + token, data=b'{"controller":"pid-smc","max_evals":100000}',
         headers={"Content-Type": "application/json"})
    time.sleep(1.0)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=30)
        check(True, f"Ctrl-C during a tune stopped the server in {time.monotonic() - t0:.2f} s")
    except subprocess.TimeoutExpired:
        proc.kill()
        check(False, "Ctrl-C during a tune stopped the server within 30 s")
    check(listing() == before, "the output folders are as they were")
    if failures:
        sys.exit(f"{len(failures)} checks failed")


main()
