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
With --bench N it measures, in the browser, the time from a slider change to
the redrawn charts over N changes and prints the median (no bound asserted).
"""
import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import time
import urllib.error
import urllib.request

ARMTUNE = sys.argv[1]
WORK = sys.argv[2]
SCREENSHOT = sys.argv[sys.argv.index("--screenshot") + 1] if "--screenshot" in sys.argv else None
BENCH = int(sys.argv[sys.argv.index("--bench") + 1]) if "--bench" in sys.argv else 0
PROBLEM = sys.argv[sys.argv.index("--problem") + 1] if "--problem" in sys.argv else None
os.makedirs(WORK, exist_ok=True)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def start_server():
    args = [ARMTUNE, "serve", "--port", "0"] + (["--problem", PROBLEM] if PROBLEM else ["--set", "2"])
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=WORK)
    url = proc.stdout.readline().strip()
    if not url.startswith("http://"):
        print(proc.stderr.read())
        sys.exit("armtune serve printed no URL")
    return proc, url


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
    check(status == 409 and b"one at a time" in body, f"a second tune is refused: {status} {body[:80]}")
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
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import WebDriverWait

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in ["--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu", "--window-size=1500,1000",
              f"--user-data-dir={WORK}/chromium-profile", "--no-first-run", "--disable-extensions"]:
        opts.add_argument(a)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    try:
        driver.get(url)
        wait = WebDriverWait(driver, 60)
        wait.until(lambda d: d.execute_script("return window.armtune && window.armtune.ready"))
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
        def same(text, v):
            if isinstance(v, list):
                parts = text.split(" ")
                return len(parts) == len(v) and all(same(p, x) for p, x in zip(parts, v))
            return text == "-" if v is None else float(text) == float(f"{v:.6g}")
        for key, text in shown.items():
            v = cli["metrics"][key]
            check(same(text, v), f"{key}: page {text} = simulate --json {v}")
        check(set(shown) == set(cli["metrics"]), "the page shows every metric simulate --json prints")
        # A 200-evaluation tune started from the page: progress streamed, the
        # result the CLI's tune with the same seed, loaded into the sliders,
        # saved as a report folder that verify accepts.
        max_evals = driver.find_element(By.ID, "max-evals")
        max_evals.clear()
        max_evals.send_keys("200")
        driver.find_element(By.ID, "seed").send_keys("7")
        driver.find_element(By.ID, "tune").click()
        try:
            wait.until(lambda d: d.execute_script("return window.armtune.tuneResult !== null"))
        except Exception:
            print("tune status on the page:", driver.find_element(By.ID, "tune-status").text)
            for entry in driver.get_log("browser"):
                print("browser:", entry)
            raise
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
        wait.until(lambda d: d.execute_script("return window.armtune.saved !== null"))
        folder = driver.execute_script("return window.armtune.saved")
        v = subprocess.run([ARMTUNE, "verify", os.path.join(folder, "report.json")], cwd=WORK, capture_output=True, text=True)
        check(v.returncode == 0, f"armtune verify accepts the saved {folder}/report.json: {v.stdout.strip()[:200]}")
        if SCREENSHOT:
            driver.save_screenshot(SCREENSHOT)
            print("screenshot:", SCREENSHOT)
        if BENCH:
            driver.execute_script("window.armtune.redrawMs = []")
            for k in range(BENCH):
                n = driver.execute_script("return window.armtune.responses")
                slider.send_keys(Keys.ARROW_LEFT if k % 2 else Keys.ARROW_RIGHT)
                wait.until(lambda d: d.execute_script(
                    "return window.armtune.responses > arguments[0] && !window.armtune.pending", n))
            ms = driver.execute_script("return window.armtune.redrawMs")
            print(f"latency from a slider change to the redrawn charts: median {statistics.median(ms):.1f} ms over "
                  f"{len(ms)} changes (min {min(ms):.1f}, max {max(ms):.1f})")
    finally:
        driver.quit()


def main():
    proc, url = start_server()
    try:
        security(url)
        browser(url)
        # Ctrl-C: the server stops.
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
            check(True, f"Ctrl-C stopped the server in {time.monotonic() - t0:.2f} s")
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
