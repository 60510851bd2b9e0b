"""Shared by the browser test and the latency benchmark: start `armtune
serve` and open its page in Debian's headless Chromium (python3-selenium
driving chromium-driver)."""
import os
import subprocess
import sys


def start_server(armtune, work, problem_args):
    """armtune serve --port 0 in `work`; returns (process, printed URL)."""
    # stderr to a file: a pipe nobody reads would block the server once full.
    err_path = os.path.join(work, "serve-stderr.txt")
    # ARMTUNE_SERVE_WRAP="gdb -batch -ex run -ex bt --args" runs it under a debugger.
    wrap = os.environ.get("ARMTUNE_SERVE_WRAP", "").split()
    with open(err_path, "a") as err:
        proc = subprocess.Popen(wrap + [armtune, "serve", "--port", "0"] + problem_args, stdout=subprocess.PIPE,
                                stderr=err, text=True, cwd=work)
    url = ""
    while not url.startswith("http://"):
        line = proc.stdout.readline()
        if not line:
            break
        url = line.strip()
    if not url.startswith("http://"):
        with open(err_path) as f:
            sys.exit("armtune serve printed no URL: " + f.read())
    return proc, url


def chromium(work, width=1500, height=1000):
    """A headless Chromium with its own profile under `work`."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in ["--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
              f"--window-size={width},{height}", f"--user-data-dir={work}/chromium-profile", "--no-first-run",
              "--disable-extensions"]:
        opts.add_argument(a)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)


def open_page(driver, url, timeout=60):
    """Loads the page and waits for its first simulation; returns the WebDriverWait."""
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(url)
    wait = WebDriverWait(driver, timeout)
    wait.until(lambda d: d.execute_script("return window.armtune && window.armtune.ready"))
    return wait


def slider_latencies(driver, wait, changes):
    """Moves the first gain's slider `changes` times with the keyboard, one
    change at a time, and returns the page's own measurements (ms): from the
    input event to the redrawn charts and table."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    names = driver.execute_script(
        "return window.armtune.problem.controllers.find(c => c.controller === window.armtune.controller).names")
    slider = driver.find_element(By.ID, "slider-" + names[0])
    slider.click()
    wait.until(lambda d: d.execute_script("return !window.armtune.pending && !window.armtune.again"))
    driver.execute_script("window.armtune.redrawMs = []")
    for k in range(changes):
        n = driver.execute_script("return window.armtune.responses")
        slider.send_keys(Keys.ARROW_LEFT if k % 2 else Keys.ARROW_RIGHT)
        wait.until(lambda d: d.execute_script("return window.armtune.responses > arguments[0] && !window.armtune.pending", n))
    return driver.execute_script("return window.armtune.redrawMs")
