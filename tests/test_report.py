"""The report of the smoke run opens offline in headless Chromium and shows every figure."""

import shutil
import time

import pytest

from workflow_util import snakemake

CHROMIUM, CHROMEDRIVER = shutil.which("chromium"), shutil.which("chromedriver")


@pytest.mark.quick
def test_chromium_and_chromedriver_are_installed():
    assert CHROMIUM and CHROMEDRIVER, "Debian's chromium and chromium-driver are needed (tools/install.sh test)"


# s: a bound for a loaded machine, not a timing: every wait ends as soon as its condition holds.
# 120 s was not enough once the suite ran on two workers (the other worker keeps both cores busy
# while Chromium lays out the report): a clean-clone run timed out on one click, which passed alone
RENDER_TIMEOUT = 360
STEP_TIMEOUT = 30  # open_view: a click's view not shown by then, the view is opened again from a fresh load
CATEGORIES = ("Case 1", "Case 2", "Application", "Independence", "Numerics", "Ensemble size")


@pytest.fixture(scope="module")
def report(smoke_run):
    workdir, configfile = smoke_run
    snakemake(workdir, "--report", str(workdir / "results" / "smoke" / "report.html"), configfile=configfile)
    return workdir / "results" / "smoke" / "report.html"


def test_the_report_builds_without_yade(smoke_run):
    """Building the report reads finished results only: with a YADE launcher that is not on PATH
    (a laptop that copied a cluster's results) the report is written and holds every category."""
    import yaml

    workdir, configfile = smoke_run
    config = yaml.safe_load(configfile.read_text())
    config["yade"]["executable"] = "yade-2099.01"
    no_yade = workdir / "no_yade.yaml"
    no_yade.write_text(yaml.safe_dump(config))
    out = workdir / "report_without_yade.html"
    snakemake(workdir, "--report", str(out), configfile=no_yade)
    text = out.read_text()
    assert len(text) > 100_000
    for category in CATEGORIES:
        assert category in text, category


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


def wait_for(find, timeout=RENDER_TIMEOUT):
    deadline = time.time() + timeout
    while time.time() < deadline:
        found = find()
        if found:
            return found
        time.sleep(0.1)
    return find()


def click_text(driver, text, timeout=RENDER_TIMEOUT):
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
    """(content hash, natural width) of every PNG the page shows now (none while it renders)."""
    from selenium.common.exceptions import StaleElementReferenceException
    from selenium.webdriver.common.by import By

    try:
        images = [
            i
            for i in driver.find_elements(By.TAG_NAME, "img")
            if (i.get_attribute("src") or "").startswith("data:image/png")
        ]
        return [
            (hash(i.get_attribute("src")), driver.execute_script("return arguments[0].naturalWidth", i)) for i in images
        ]
    except StaleElementReferenceException:  # replaced while read: not rendered yet
        return []


def rows(driver):
    from selenium.webdriver.common.by import By

    return driver.find_elements(By.XPATH, "//tr[td]")


def test_report_loads_offline_with_the_study_categories(report, browser):
    from selenium.webdriver.common.by import By

    browser.get(report.as_uri())
    # the page renders in parts (the sidebar's categories before the front page's text): wait for both
    body = wait_for(
        lambda: (
            browser.find_element(By.TAG_NAME, "body").text
            if all(t in browser.find_element(By.TAG_NAME, "body").text for t in ("Case 1", "Stress statistics"))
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


def view_state(driver):
    """What the current view shows once rendered: ("rows", n) when it lists n results, ("menu",
    entries) when it lists the subcategories of a category; None while the page still shows the top
    level (its sidebar lists the categories) or nothing yet."""
    from selenium.common.exceptions import StaleElementReferenceException

    try:
        found = rows(driver)
        if found:
            return ("rows", len(found))
        entries = sidebar_entries(driver)
    except StaleElementReferenceException:
        return None
    return ("menu", entries) if entries and not set(entries) & set(CATEGORIES) else None


def shown_path(driver):
    """The entries the sidebar shows under its "Results" link: [category] in a category's view,
    [category, subcategory, …] deeper; None at the top level (whose heading is "RESULTS")."""
    from selenium.common.exceptions import StaleElementReferenceException
    from selenium.webdriver.common.by import By

    try:
        lines = driver.find_element(By.TAG_NAME, "body").text.splitlines()
    except StaleElementReferenceException:
        return None
    return lines[lines.index("Results") + 1 :] if "Results" in lines else None


def open_view(driver, report, path):
    """Open the category (path [category]) or subcategory ([category, sub]) view and wait until it is
    rendered: returns its view_state. A subcategory view is a list of results.

    A click on a category can land on the sidebar while it re-renders, and be lost or hit the entry
    that takes its place: a clean-clone .ci/run under two workers waited 360 s for a subcategory in
    the view of another category, where it never shows. So each click is checked by the path the
    sidebar shows, and a view not reached within STEP_TIMEOUT is opened again from a fresh load."""
    from selenium.common.exceptions import TimeoutException
    from selenium.webdriver.support.ui import WebDriverWait

    def reached(depth, final):
        def check(d):
            shown = shown_path(d)
            if shown is None or shown[:depth] != path[:depth]:
                return False
            state = view_state(d)
            if not state or (final and len(path) > 1 and state[0] != "rows"):
                return False  # the menu it was opened from may still be shown: wait for the results
            return state

        return check

    deadline = time.time() + RENDER_TIMEOUT
    while True:
        driver.get(report.as_uri())
        try:
            for k, name in enumerate(path):
                # the first entry waits for the page to render; a later one is shown at once or never
                click_text(driver, name, max(STEP_TIMEOUT, deadline - time.time()) if k == 0 else STEP_TIMEOUT)
                state = WebDriverWait(driver, STEP_TIMEOUT, poll_frequency=0.1).until(
                    reached(k + 1, k == len(path) - 1), f"{path[: k + 1]} not shown"
                )
            return state
        except (AssertionError, TimeoutException) as err:
            if time.time() > deadline:
                raise AssertionError(f"the view {path} did not open within {RENDER_TIMEOUT} s: {err}") from err


def test_report_shows_every_figure(report, browser, smoke_run):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    workdir, _ = smoke_run
    figures = sorted(p.relative_to(workdir) for p in (workdir / "results").rglob("figures/*.png"))
    leaves = {}  # category or (category, subcategory) views → their number of results
    for category in CATEGORIES:
        kind, what = open_view(browser, report, [category])
        if kind == "rows":
            leaves[(category,)] = what
        else:
            for sub in what:
                leaves[(category, sub)] = open_view(browser, report, [category, sub])[1]
    seen = set()  # the figures (by content) the browser has shown
    for path, n_rows in leaves.items():
        for i in range(n_rows):
            open_view(browser, report, list(path))  # the list again: a result's view replaces it
            eye = rows(browser)[i].find_elements(By.XPATH, ".//a[@iconname='eye']")
            # a table's eye is a download link (href data:text/csv…); a figure's opens it in the page
            if not eye or (eye[0].get_attribute("href") or "").startswith("data:"):
                continue
            eye[0].click()
            shown = WebDriverWait(browser, RENDER_TIMEOUT, poll_frequency=0.1).until(
                lambda d: [(src, w) for src, w in shown_png(d) if w > 0], f"result {i} of {path} showed no figure"
            )
            for src, width in shown:
                assert width > 100, (path, i)
                seen.add(src)
    assert len(seen) >= len(figures), (len(seen), figures, leaves)
