"""Shared pytest hooks."""

# Lines the analysis tests report at the end of the run (the tightness of Lipschitz bounds).
REPORT_LINES: list[str] = []


def pytest_terminal_summary(terminalreporter):
    if REPORT_LINES:
        terminalreporter.section("Lipschitz bound tightness (sampled max of |f(p)|/d and |f(p)-f(q)|/|p-q|, over L)")
        for line in REPORT_LINES:
            terminalreporter.write_line(line)
