"""The report of the smoke run opens offline in headless Chromium and shows every figure."""

import shutil
import time

import pytest

from workflow_util import snakemake

CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")


def test_chromium_and_chromedriver_are_installed():
    assert CHROMIUM and CHROMEDRIVER, "Debian's chromium and chromium-driver are needed (tools/install.sh test)"


CATEGORIES = ("Case 1", "Case 2", "Application", "Independence", "Numerics", "Ensemble size")


@pytest.fixture(scope="module")
def report(smoke_run):
    workdir, configfile = smoke_run
    snakemake(workdir, "--report", str(workdir / "results" / "smoke" / "report.html"), configfile=configfile)
    return workdir / "results" / "smoke" / "report.html"


@pytest.fixture(scope="module")
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1400,1000",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)  # no driver download
    yield driver
    driver.quit()


def wait_for(find, timeout=10.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        found = find()
        if found:
            return found
        time.sleep(0.1)
    return find()


def click_text(driver, text, timeout=10.0):
    """Click the element showing `text`. The report's sidebar re-renders just after a page load, so a
    click can land on the list that is being replaced (intercepted or stale): find it again and retry."""
    from selenium.common.exceptions import ElementClickInterceptedException, StaleElementReferenceException
    from selenium.webdriver.common.by import By

    def clicked():
        element = driver.find_elements(
            By.XPATH,
            f"//span[normalize-space(text())='{text}'] | "
            f"//*[self::a or self::li or self::div][normalize-space(text())='{text}']",
        )
        if not element:
            return False
        try:
            element[0].click()
        except (ElementClickInterceptedException, StaleElementReferenceException):
            return False
        return True

    assert wait_for(clicked, timeout), f"no clickable '{text}' in the report within {timeout} s"


def shown_png(driver):
    from selenium.webdriver.common.by import By

    images = wait_for(
        lambda: [
            i
            for i in driver.find_elements(By.TAG_NAME, "img")
            if (i.get_attribute("src") or "").startswith("data:image/png")
        ]
    )
    return [
        (hash(i.get_attribute("src")), driver.execute_script("return arguments[0].naturalWidth", i)) for i in images
    ]


def rows(driver):
    from selenium.webdriver.common.by import By

    return driver.find_elements(By.XPATH, "//tr[td]")


def test_report_loads_offline_with_the_study_categories(report, browser):
    from selenium.webdriver.common.by import By

    browser.get(report.as_uri())
    body = wait_for(
        lambda: (
            browser.find_element(By.TAG_NAME, "body").text
            if "Case 1" in browser.find_element(By.TAG_NAME, "body").text
            else ""
        )
    )
    for category in CATEGORIES:
        assert category in body, category
    assert "Stress statistics" in body


def sidebar_entries(driver):
    from selenium.webdriver.common.by import By

    return [
        a.text.strip()
        for a in driver.find_elements(By.XPATH, "//a[@href='#'][*[local-name()='svg']][span]")
        if a.text.strip()
    ]


def open_view(driver, report, path):
    driver.get(report.as_uri())
    for name in path:
        click_text(driver, name)
    time.sleep(0.3)


def test_report_shows_every_figure(report, browser, smoke_run):
    from selenium.webdriver.common.by import By

    workdir, _ = smoke_run
    figures = sorted(p.relative_to(workdir) for p in (workdir / "results").rglob("figures/*.png"))
    leaves = []  # category or (category, subcategory) views
    for category in CATEGORIES:
        open_view(browser, report, [category])
        if wait_for(lambda: rows(browser), 2):
            leaves.append([category])
        else:
            leaves += [[category, sub] for sub in sidebar_entries(browser)]
    seen = set()  # the figures (by content) the browser has shown
    for path in leaves:
        open_view(browser, report, path)
        for i in range(len(wait_for(lambda: rows(browser), 5))):
            if len(rows(browser)) <= i:  # the result view replaced the list: come back
                open_view(browser, report, path)
            eye = rows(browser)[i].find_elements(By.XPATH, ".//a[@iconname='eye']")
            if eye:
                eye[0].click()
                new = wait_for(lambda: [(src, w) for src, w in shown_png(browser) if src not in seen], 5)
                for src, width in new:
                    assert width > 100, (path, i)
                    seen.add(src)
    assert len(seen) >= len(figures), (len(seen), figures, leaves)
