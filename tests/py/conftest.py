"""The markers of the Python tests. The sanitizer builds run the suite once
more against the instrumented library and CLI (CMakeLists.txt,
library_pytest_sanitized) with -m "not python_side and not statistical":
what those markers name adds time there and no native code the other
tests do not run (docs/reliability.md, "The test run")."""


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "python_side: tests the add-on's or the farm's Python; its native calls, "
        "if any, are made by other tests too")
    config.addinivalue_line(
        "markers", "statistical: a verdict over many samples of code paths that cheaper "
        "tests take too (its cost is in its sample count)")
