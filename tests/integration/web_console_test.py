"""The web console in a real browser: the demo bench (examples/demo.toml, on private paths and free ports so
it runs beside other demos: demo_bench.py) with `--web 127.0.0.1:0` is opened in Debian's chromium
(chromium-driver, python3-selenium). All 18 parameters appear; a bias injected from the fault panel turns its parameter FAILED
and its detection appears with a time to detect; clearing it brings the parameter back to OK; the verdict
shows at the end. The API's security: a POST without the token, with a foreign Origin or a foreign Host is
403, a bad request is 400 with the control parser's message, /api/status is `hilgate ctl status`. No
Content-Security-Policy violation in the browser's log. A screenshot is saved as an artefact, and the
frame rate with 18 parameters x 10 minutes of plots is measured with requestAnimationFrame and printed
(reported, not asserted)."""
import json, os, re, shutil, subprocess, sys, tempfile, time, urllib.error, urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from demo_bench import write_demo_bench
from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select, WebDriverWait

hilgate = os.environ["HILGATE"]
build = os.environ.get("HILGATE_BUILD_DIR", tempfile.gettempdir())
artefacts = os.path.join(build, "artifacts")
os.makedirs(artefacts, exist_ok=True)
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what, file=sys.stderr)
    return cond


def request(url, method="GET", body=None, headers=None):
    req = urllib.request.Request(url, method=method, data=body.encode() if body is not None else None,
                                 headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, r.read().decode()
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode()


log = open(os.path.join(artefacts, "web_console_demo.log"), "w+")
bench_dir = tempfile.mkdtemp(prefix="web-console-", dir=build)
bench = write_demo_bench(bench_dir)
demo = subprocess.Popen([hilgate, "run", bench, "--web", "127.0.0.1:0", "--no-status", "--no-record",
                         "--speed", "6", "--duration", "420"], stdout=log, stderr=subprocess.STDOUT)
driver = None
try:
    url = None
    for _ in range(200):
        log.seek(0)
        lines = [l for l in log.read().splitlines() if l.startswith("web console: ")]
        if lines:
            check(len(lines) == 1, "exactly one 'web console:' line")
            url = lines[0][len("web console: "):]
            break
        time.sleep(0.1)
    if not url:
        raise SystemExit("FAIL: no 'web console:' line")
    m = re.fullmatch(r"http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{32})", url)
    if not m:
        raise SystemExit("FAIL: the console's address is not http://127.0.0.1:PORT/?token=TOKEN: " + url)
    base, token = f"http://127.0.0.1:{m[1]}", m[2]
    bearer = {"Authorization": "Bearer " + token}

    # The API's rules, against the running demo.
    status, body = request(base + "/api/inject", "POST", "target=adc.tas_mps type=bias value=25")
    check(status == 403, f"inject without the token: {status}, not 403")
    status, _ = request(base + "/api/inject", "POST", "target=adc.tas_mps type=bias value=25",
                        {"Authorization": "Bearer " + "0" * 32})
    check(status == 403, f"inject with a wrong token: {status}, not 403")
    status, _ = request(base + "/api/clear", "POST", "", dict(bearer, Origin="http://evil.example"))
    check(status == 403, f"clear from a foreign Origin: {status}, not 403")
    status, _ = request(base + "/api/status", headers={"Host": "evil.example:" + m[1]})
    check(status == 403, f"status with a foreign Host (DNS rebinding): {status}, not 403")
    status, body = request(base + "/api/inject", "POST", "target=adc.tas_mps type=bias", bearer)
    check(status == 400 and "needs 'value'" in body, f"a bias without value: {status} {body}")
    status, body = request(base + "/api/inject", "POST", "target=adc.tas_mps type=warp value=1", bearer)
    check(status == 400 and json.loads(body)["ok"] is False, f"an unknown fault type: {status} {body}")
    status, body = request(base + "/api/status")
    ctl = subprocess.run([hilgate, "ctl", os.path.join(bench_dir, "control.sock"), "status"], capture_output=True,
                         text=True, timeout=10)
    web, sock = json.loads(body), json.loads(ctl.stdout)
    check(status == 200 and list(web) == list(sock), f"/api/status keys {list(web)} differ from ctl's {list(sock)}")
    check([p["name"] for p in web["parameters"]] == [p["name"] for p in sock["parameters"]] and
          list(web["parameters"][0]) == list(sock["parameters"][0]), "/api/status parameters are not ctl's")
    status, _ = request(base + "/")
    with urllib.request.urlopen(base + "/", timeout=10) as r:
        csp = r.headers.get("Content-Security-Policy", "")
    check("default-src 'none'" in csp and "script-src 'self'" in csp, "no strict Content-Security-Policy: " + csp)
    config = json.loads(request(base + "/api/config")[1])
    tas = next(p["name"] for p in config["parameters"] if p["model"] == "adc.tas_mps")

    options = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1500,2200",
              "--disable-gpu", "--user-data-dir=" + tempfile.mkdtemp(prefix="hg-chromium-")):
        options.add_argument(a)
    options.binary_location = "/usr/bin/chromium"
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    driver.set_script_timeout(120)
    driver.get(url)
    wait = WebDriverWait(driver, 60, poll_frequency=0.2)

    def health(name):
        return driver.find_element(By.CSS_SELECTOR, f'#params tr[data-name="{name}"] td.health').text

    wait.until(lambda d: len(d.find_elements(By.CSS_SELECTOR, "#params tbody tr")) == 18 and
               all(td.text in ("OK", "SUSPECT", "FAILED") for td in d.find_elements(By.CSS_SELECTOR, "#params td.health")))
    check(len(driver.find_elements(By.CSS_SELECTOR, "#plots .card")) == 18, "18 plot cards")
    print("web console: 18 parameters shown")
    wait.until(lambda d: health(tas) == "OK")

    # Latitude and longitude residuals and sigmas in metres, as ctl's status table (snapshot) shows them.
    positions = [p["name"] for p in config["parameters"] if p["model"].endswith(("latitude_deg", "longitude_deg"))]
    cells_js = """return arguments[0].map((n) => { const r = document.querySelector(`#params tr[data-name="${n}"]`);
        return [r.querySelector('td.residual').textContent, r.querySelector('td.sigma').textContent]; });"""
    shown = wait.until(lambda d: (lambda c: c if all(x.endswith(" m") for row in c for x in row) else None)(
        d.execute_script(cells_js, positions)))
    snapshot = json.loads(subprocess.run([hilgate, "ctl", os.path.join(bench_dir, "control.sock"), "snapshot"],
                                         capture_output=True, text=True, timeout=10).stdout)["text"]
    for name, (residual, sigma) in zip(positions, shown):
        row = next(l.split() for l in snapshot.splitlines() if l.startswith(name + " "))
        check(re.fullmatch(r"-?\d+\.\d\d m", residual) and row[4] == "m" and row[6] == "m",
              f"{name}: the page's residual '{residual}', ctl's row {row}")
        check(abs(float(sigma[:-2]) - float(row[5])) <= 0.1 * float(row[5]),
              f"{name}: the page's sigma {sigma}, ctl's {row[5]} m")
    print("web console: positions in metres:", dict(zip(positions, shown)))

    # Inject a bias on the true airspeed from the fault panel, as a user does.
    target = driver.find_element(By.ID, "f-target")
    target.clear()
    target.send_keys("adc.tas_mps")
    Select(driver.find_element(By.ID, "f-type")).select_by_visible_text("bias")
    for field, value in (("f-value", "25"), ("f-for", "600")):
        e = driver.find_element(By.ID, field)
        e.clear()
        e.send_keys(value)
    driver.find_element(By.ID, "inject").click()
    wait.until(lambda d: d.find_element(By.ID, "inject-result").text.startswith("injected"))
    wait.until(lambda d: health(tas) == "FAILED")
    print("web console: the injected bias turned", tas, "FAILED")
    # The tables are rebuilt with every state (twice a second): read a row's cells in one script.
    rows_js = """return [...document.querySelectorAll('#detections tbody tr.detected')]
        .filter((r) => r.dataset.parameter === arguments[0]).map((r) => [...r.cells].map((c) => c.textContent));"""
    cells = wait.until(lambda d: d.execute_script(rows_js, tas))[0]
    check(cells[0] == "bias adc.tas_mps" and float(cells[4]) >= 0, f"the detection row: {cells}")
    print("web console: detection", cells)
    driver.save_screenshot(os.path.join(artefacts, "web_console_failed.png"))
    driver.find_element(By.ID, "clear").click()
    wait.until(lambda d: d.find_element(By.ID, "inject-result").text.startswith("cleared"))
    wait.until(lambda d: health(tas) == "OK")
    print("web console: cleared,", tas, "recovered to OK")
    # A bad request from the page shows the control parser's message.
    driver.find_element(By.ID, "f-value").clear()
    driver.find_element(By.ID, "inject").click()
    wait.until(lambda d: d.find_element(By.ID, "inject-result").text.startswith("400"))
    shown = driver.find_element(By.ID, "inject-result").text
    check("needs 'value'" in shown, "the page does not show the parser's message: " + shown)
    print("web console: a bias without a value shows", shown)
    check(driver.execute_script("return document.querySelectorAll('#buses tbody tr').length") == 7,
          "the bus counters table does not list the demo's 7 buses")
    provoked = "/api/inject - Failed to load resource: the server responded with a status of 400"  # the bad inject
    early = [e["message"] for e in driver.get_log("browser")
             if (e["level"] == "SEVERE" or "Content Security" in e["message"]) and provoked not in e["message"]]
    check(not early, f"{len(early)} errors in the browser's log, the first: {early[:3]}")
    driver.save_screenshot(os.path.join(artefacts, "web_console.png"))

    # The end: the page shows the verdict the demo prints.
    WebDriverWait(driver, 180, poll_frequency=0.5).until(
        lambda d: d.find_element(By.ID, "verdict").text.startswith("run ended"))
    shown = driver.find_element(By.ID, "verdict").text
    rc = demo.wait(timeout=60)
    log.seek(0)
    printed = re.search(r"VERDICT: (\w+)", log.read())
    check(printed and shown == "run ended: " + printed[1], f"the page says '{shown}', the demo {printed and printed[0]}")
    print(f"web console: '{shown}', hilgate exited {rc}")

    # 18 parameters x 10 minutes of plots, fed at 20 Hz while the frame rate is counted; then the same with the
    # plots hidden, and the floor: an empty page in the same browser (what this machine's chromium does at all).
    fill_js = """
        const c = window.hilgateConsole, mode = arguments[0];
        window.frameAt = (t) => ({t, p: Array.from({length: 18}, (_, i) =>
            [Math.sin(t / 30 + i) * 100, Math.sin(t / 30 + i) * 100 + 1, 2, 1, 0.04, t % 97 < 3 ? 2 : 0, 0])});
        window.fedUntil = window.fedUntil || 10000;
        for (let k = 0; k < 12000; ++k) c.onFrame(frameAt(window.fedUntil += 0.05));
        document.querySelector('#plots').style.display = mode === 'hidden' ? 'none' : '';
        if (mode === 'plots') document.querySelector('#plots').scrollIntoView();
        else window.scrollTo(0, 0);
        window.live = setInterval(() => c.onFrame(frameAt(window.fedUntil += 0.05)), 50);
        return [...document.querySelectorAll('#plots .card')].filter((e) => {
            const r = e.getBoundingClientRect(); return r.bottom > 0 && r.top < innerHeight && r.height > 0; }).length;
    """
    measure_js = """const done = arguments[arguments.length - 1], c = window.hilgateConsole;
        c.measureFps(2000).then(() => c.measureFps(8000)).then((fps) => { clearInterval(window.live); done([fps, c.points()]); });"""
    driver.execute_cdp_cmd("Performance.enable", {})

    def main_thread_ms():  # the renderer's main-thread time (tasks, of which script), ms
        m = {m["name"]: m["value"] for m in driver.execute_cdp_cmd("Performance.getMetrics", {})["metrics"]}
        return m["TaskDuration"] * 1000, m["ScriptDuration"] * 1000

    def measure(mode):
        cards = driver.execute_script(fill_js, mode)
        time.sleep(2)  # the frame rate's warm-up: the page is fed and redraws meanwhile
        (task0, script0), t0 = main_thread_ms(), time.monotonic()
        fps, points = driver.execute_async_script(measure_js)
        (task1, script1), dt = main_thread_ms(), time.monotonic() - t0
        return fps, points, cards, (task1 - task0) / dt, (script1 - script0) / dt

    fps, points, top_cards, top_task, top_script = measure("top")
    plots, _, plot_cards, plots_task, plots_script = measure("plots")
    hidden, _, _, hidden_task, hidden_script = measure("hidden")
    errors = [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE" or "Content Security" in e["message"]]
    check(not errors, f"{len(errors)} errors in the browser's log, the first: {errors[:3]}")
    driver.get("about:blank")
    floor = driver.execute_async_script("""
        const done = arguments[arguments.length - 1]; let n = 0, t0 = null;
        const tick = (t) => { if (t0 === null) t0 = t; ++n; if (t - t0 < 8000) requestAnimationFrame(tick); else done(n * 1000 / (t - t0)); };
        setTimeout(() => requestAnimationFrame(tick), 2000);
    """)
    with open("/proc/loadavg") as f:
        load = f.read().split()[0]
    print(f"web console: frames/s (requestAnimationFrame) with 18 parameters x 10 min (54 plots of {points} points) "
          f"fed at 20 Hz: {fps:.1f} at the page's top ({top_cards} of 18 plot cards on screen), {plots:.1f} scrolled "
          f"to the plots ({plot_cards} on screen), {hidden:.1f} with the plots hidden; floor (an empty page) "
          f"{floor:.1f}; ratios {fps / floor:.2f}, {plots / floor:.2f}, {hidden / floor:.2f}; main thread "
          f"{top_task:.0f}, {plots_task:.0f}, {hidden_task:.0f} ms/s (script {top_script:.0f}, {plots_script:.0f}, "
          f"{hidden_script:.0f}); headless chromium on this machine, load average {load}")
finally:
    if driver:
        driver.quit()
    if demo.poll() is None:
        demo.terminate()
        demo.wait(timeout=30)
    shutil.rmtree(bench_dir, ignore_errors=True)
    log.seek(0)
    if failures:
        print(log.read()[-3000:], file=sys.stderr)
if failures:
    sys.exit(1)
print("web console: PASS")
