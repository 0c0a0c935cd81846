"""The report tests draw the test-sized treatment run of tests/python/conftest.py (the paper's
case with few samples, 1 m cells and a narrow lock-angle range, two tasks), made once a session."""
import pytest

import freeswing as fs

@pytest.fixture(scope="session")
def tiny_html(tiny_treated):
    """(folder, summary) of the tiny run with the interactive report."""
    return tiny_treated


@pytest.fixture(scope="session")
def tiny_data(tiny_html):
    from freeswing.report import RunData

    return RunData.from_folder(tiny_html[0], fs.data_path("robots", "ssrms_bupt.yaml"))
