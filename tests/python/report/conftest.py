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


@pytest.fixture(scope="session")
def smaller_scenario(tiny_scenario, tmp_path_factory):
    """The test-sized scenario made smaller still (~0.2 s of compute): one task, fewer samples."""
    text = tiny_scenario.read_text()
    for old, new in [("name: tiny_j2", "name: smaller_j2"), ("range_deg: [86, 98]", "range_deg: [92, 96]"),
                     ("samples: 5000", "samples: 1000"), ("samples: 20000", "samples: 4000"), ("dt: 0.004", "dt: 0.01"),
                     ("  compare_with: [astar]\n", ""), ("    - {name: far, goal: [2.0, 4.0, 2.0]}\n", "")]:
        assert old in text, old
        text = text.replace(old, new)
    p = tmp_path_factory.mktemp("smaller") / "smaller_j2.yaml"
    p.write_text(text)
    return p
