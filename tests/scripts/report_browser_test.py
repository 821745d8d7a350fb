"""The HTML reports in a real browser: headless Chromium through Selenium loads each report
(`replicate --seeds --report`, `sweep --report`, `plan --report`) from a file:// URL, and the test requires that
the page logs no console error, makes no network request, has the claim table's rows, draws every
figure with a non-zero size, and gives a screenshot that is not blank.
    report_browser_test.py HRCSIM WORK_DIR
"""
import os
import struct
import subprocess
import sys
import zlib

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By


def png_pixels_vary(png: bytes) -> bool:
    """Whether a PNG's decoded rows hold more than one colour (a blank page is one colour)."""
    assert png[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", 0
    while pos < len(png):
        length, kind = struct.unpack(">I4s", png[pos:pos + 8])
        data = png[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width = struct.unpack(">I", data[:4])[0]
        elif kind == b"IDAT":
            idat += data
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = len(raw) // max(1, len(raw) // (width * 4 + 1))
    # Filter bytes aside, a one-colour image's rows are identical runs; count distinct bytes.
    distinct = set(raw[1:stride]) | set(raw[len(raw) // 2: len(raw) // 2 + stride])
    return len(set(raw)) > 8 and len(distinct) > 2


def main() -> int:
    hrcsim, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    replicate = os.path.join(work, "replicate.html")
    sweep = os.path.join(work, "sweep.html")
    subprocess.run([hrcsim, "replicate", "--subjects", "20", "--seeds", "6", "--threads", "2",
                    "--report", replicate], check=True, stdout=subprocess.DEVNULL)
    subprocess.run([hrcsim, "sweep", "--vary", "timing.interval=50:90:20", "--reps", "3",
                    "--subjects", "10", "--quiet", "--point", "--out", os.path.join(work, "s.csv"),
                    "--report", sweep], check=True, stdout=subprocess.DEVNULL)
    # Over a (two-particle, so unconverged) posterior: the reports show where the draws came from,
    # the predictive bands beside the mean's CI, and each claim's probability.
    particles = os.path.join(work, "particles.csv")
    with open(particles, "w", encoding="utf-8") as f:
        f.write("human.proximity_slowdown,robot.deliver_s,weight,distance\n0.2,3,0.25,1\n0.6,8,0.75,2\n")
    sweep_post = os.path.join(work, "sweep_posterior.html")
    replicate_post = os.path.join(work, "replicate_posterior.html")
    subprocess.run([hrcsim, "sweep", "--vary", "timing.interval=50:90:20", "--reps", "3",
                    "--subjects", "10", "--quiet", "--out", os.path.join(work, "sp.csv"),
                    "--posterior", particles, "--allow-unconverged", "--report", sweep_post],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    subprocess.run([hrcsim, "replicate", "--subjects", "20", "--posterior", particles,
                    "--posterior-draws", "6", "--allow-unconverged", "--report", replicate_post],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    plan = os.path.join(work, "plan.html")
    subprocess.run([hrcsim, "plan", "--subjects", "6,12", "--reps", "4", "--point", "--threads", "2",
                    "--report", plan], check=True, stdout=subprocess.DEVNULL)
    for path in (replicate, sweep, sweep_post, replicate_post, plan):
        text = open(path, encoding="utf-8").read()
        for external in ("http://", "https://", "<script", "@import", "url("):
            if external in text.replace('xmlns="http://www.w3.org/2000/svg"', ""):
                print(f"{path}: not self-contained: contains {external!r}")
                return 1

    options = Options()
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1200,2400",
                 "--disable-dev-shm-usage"):
        options.add_argument(flag)
    options.binary_location = "/usr/bin/chromium"
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    try:
        for path, rows_id, least_rows, figures in ((replicate, "claims", 10, 2),
                                                   (sweep, "comparisons", 6, 2),
                                                   (sweep_post, "comparisons", 6, 4),
                                                   (replicate_post, "claims", 10, 2),
                                                   (plan, "plan", 32, 16)):
            driver.get("file://" + os.path.abspath(path))
            errors = [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
            if errors:
                print(f"{path}: console errors: {errors}")
                return 1
            rows = driver.find_elements(By.CSS_SELECTOR, f"#{rows_id} tbody tr")
            if len(rows) < least_rows:
                print(f"{path}: #{rows_id} has {len(rows)} rows, expected at least {least_rows}")
                return 1
            svgs = driver.find_elements(By.CSS_SELECTOR, "svg.figure")
            if len(svgs) != figures:
                print(f"{path}: {len(svgs)} figures, expected {figures}")
                return 1
            for svg in svgs:
                box = driver.execute_script(
                    "const r = arguments[0].getBoundingClientRect(); return [r.width, r.height];", svg)
                if not (box[0] > 100 and box[1] > 50):
                    print(f"{path}: a figure renders at {box}")
                    return 1
                marks = svg.find_elements(By.CSS_SELECTOR, "rect, path")
                if len(marks) < 4:
                    print(f"{path}: a figure has {len(marks)} marks")
                    return 1
            if path == replicate and not driver.find_elements(By.CSS_SELECTOR, "#seeds tbody tr"):
                print(f"{path}: no reproduction rates although --seeds ran")
                return 1
            if path == sweep:
                said = driver.find_element(By.ID, "point").text
                if "Monte Carlo precision at one parameter point" not in said:
                    print(f"{path}: a --point sweep does not say what its intervals are: {said!r}")
                    return 1
            if path in (sweep_post, replicate_post):
                said = driver.find_element(By.ID, "posterior").text
                if "SHA-256" not in said or "NOT converged" not in said:
                    print(f"{path}: the posterior's provenance is not shown: {said!r}")
                    return 1
                heads = [h.text for h in driver.find_elements(By.CSS_SELECTOR, f"#{rows_id} thead th")]
                wanted = "prob_less" if path == sweep_post else "posterior P(reproduced) [95 %]"
                if wanted not in heads:
                    print(f"{path}: no {wanted!r} column in {heads}")
                    return 1
            if path == plan:
                said = driver.find_element(By.ID, "mode").text
                if "Power at one parameter point" not in said:
                    print(f"{path}: a --point plan does not say what its probabilities are: {said!r}")
                    return 1
                if len(driver.find_elements(By.CSS_SELECTOR, "#n_for tbody tr")) != 16:
                    print(f"{path}: #n_for does not have a row per claim")
                    return 1
            if path.startswith(os.path.join(work, "replicate")) and not driver.find_elements(By.ID, "legend"):
                print(f"{path}: no legend")
                return 1
            shot = driver.get_screenshot_as_png()
            open(path + ".png", "wb").write(shot)
            if not png_pixels_vary(shot):
                print(f"{path}: the screenshot is blank")
                return 1
    finally:
        driver.quit()
    print("report_browser_test: the five reports load in Chromium with rows, figures and no errors")
    return 0


if __name__ == "__main__":
    sys.exit(main())
