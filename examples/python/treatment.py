"""The whole treatment (README): the C++ pipeline of a scenario, here stopped after the study and
after the adjustment with StopAfter (the atlas's rows stop after the paths). Test-sized copy of
the paper's case."""
import tempfile
from pathlib import Path

import freeswing as fs
from freeswing._core import Outcome, StopAfter, treat

text = fs.data_path("scenarios", "paper_j2.yaml").read_text()
robot = fs.data_path("robots", "ssrms_bupt.yaml")
text = (text.replace("robot: ../robots/ssrms_bupt.yaml", f"robot: {robot}")
            .replace("samples: 400000", "samples: 3000").replace("seeds: 2", "seeds: 1")
            .replace("step_deg: 1", "step_deg: 4\n  range_deg: [86, 98]"))
with tempfile.TemporaryDirectory() as d:
    p = Path(d) / "tiny.yaml"
    p.write_text(text + "\n")
    study = treat(str(p), stop_after=StopAfter.study)
    print(f"study: {study.outcome.name} after {study.stage.name}: lock J2 at {study.lock.best_angle_deg:.0f} deg")
    adj = treat(str(p), stop_after=StopAfter.adjustment)
    print(f"adjustment: {adj.outcome.name} after {adj.stage.name}: braked at {adj.lock_angle * 57.29577951308232:.2f} deg")
    assert study.outcome == Outcome.done and adj.lock.best_angle == adj.adjustment.target
