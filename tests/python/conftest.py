import numpy as np
import pytest

import freeswing as fs


@pytest.fixture(scope="session")
def bupt():
    return fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))


@pytest.fixture(scope="session")
def canadarm2():
    return fs.Robot.from_file(str(fs.data_path("robots", "canadarm2.yaml")))


@pytest.fixture(scope="session")
def canadarm2_urdf():
    return fs.Robot.from_file(str(fs.data_path("robots", "canadarm2.urdf")))


def random_q(robot, n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(n, robot.n))
