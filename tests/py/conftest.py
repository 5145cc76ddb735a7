"""The markers of the Python tests, and the process state every test gets
back as it found it.

Markers: the sanitizer builds run the suite once more against the
instrumented library and CLI (CMakeLists.txt, library_pytest_sanitized)
with -m "not python_side and not statistical": what those markers name adds
time there and no native code the other tests do not run
(docs/reliability.md, "The test run")."""

import signal

import pytest

# Dispositions a test may change in its own process (the farm's worker,
# run in-process, ignores SIGTERM once a task is cancelled or requeued, as
# its process is about to end). Children inherit an ignored signal, so a
# later test in the same worker would start programs deaf to it.
RESTORED_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "python_side: tests the add-on's or the farm's Python; its native calls, "
        "if any, are made by other tests too")
    config.addinivalue_line(
        "markers", "statistical: a verdict over many samples of code paths that cheaper "
        "tests take too (its cost is in its sample count)")


@pytest.fixture(autouse=True)
def _signal_dispositions_restored():
    saved = {number: signal.getsignal(number) for number in RESTORED_SIGNALS}
    yield
    for number, handler in saved.items():
        if signal.getsignal(number) is not handler and handler is not None:
            signal.signal(number, handler)
