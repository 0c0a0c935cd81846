"""The Python API at the edges: thread counts beyond what libgomp can
create ended the process ("libgomp: Thread creation failed", once SIGSEGV); a broadcast batch too
big to copy was reported as "expected a numeric array"; batch outputs were not held to the memory
budget (jacobian allocated 3.4 GB over the 2 GiB default, ik_locked_batch at 2e7 rows raised
std::bad_alloc); wrong argument types gave pybind11's TypeError or a plain ValueError; messages
said "inf deg" or printed 309-digit numbers. Reproducers that could end the process run in a
subprocess with a deadline."""
import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import freeswing as fs

DEADLINE_S = 10


def run_py(code, timeout=DEADLINE_S):
    r = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                       timeout=timeout)
    assert r.returncode == 0 and "Traceback" not in r.stderr, (r.returncode, r.stderr[-2000:])
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_thread_counts_are_bounded_under_an_address_space_limit():
    """set_num_threads(1000) under a 4.5 GB address-space limit ended the process in libgomp.
    Above CAPS['max_threads'] it is an InputError; the maximum itself runs a parallel batch."""
    got = run_py("""
        import json, resource
        resource.setrlimit(resource.RLIMIT_AS, (int(4.5 * 2**30), int(4.5 * 2**30)))
        import numpy as np, freeswing as fs
        out = {}
        for n in (1000, 10000, 2**31):
            try:
                fs.set_num_threads(n)
                out[str(n)] = "accepted"
            except fs.InputError as e:
                out[str(n)] = str(e)
        top = int(fs._core.CAPS["max_threads"])
        fs.set_num_threads(top)
        r = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
        T = r.fk(np.zeros((20000, r.n)))
        out["threads"] = fs.num_threads()
        out["finite"] = bool(np.isfinite(T).all())
        out["top"] = top
        print(json.dumps(out))
    """)
    for n in ("1000", "10000", "2147483648"):
        assert "above the maximum of" in got[n] and "threads" in got[n], got
    assert got["threads"] == got["top"] == 256 and got["finite"]


@pytest.mark.parametrize("bad", ["4", 2.5, 2**31, None, [2], True])
def test_set_num_threads_wrong_types_are_input_errors(bad):
    before = fs.num_threads()
    with pytest.raises(fs.InputError, match="threads"):
        fs.set_num_threads(bad)
    assert fs.num_threads() == before


def test_a_broadcast_batch_too_big_to_copy_is_about_memory(bupt):
    huge = np.broadcast_to(np.zeros(bupt.n), (10**10, bupt.n))  # 560 GB as a copy, 56 bytes as a view
    for f in (bupt.fk, bupt.jacobian):
        with pytest.raises(fs.InputError, match="memory") as e:
            f(huge)
        assert "expected a numeric array" not in str(e.value) and "q:" in str(e.value)


def test_batch_outputs_are_checked_against_the_memory_budget(bupt):
    """np.zeros is not touched (calloc): the inputs cost no memory, the refusal comes before the
    output (jacobian: 2e7 x 6 x 7 float64 = 6.7 GB) or the per-pose buffers are allocated."""
    budget = fs._core.default_memory_budget()
    Q = np.zeros((2 * 10**7, bupt.n))
    with pytest.raises(fs.InputError, match=r"output array of shape \(20000000, 6, 7\).*above the memory budget"):
        bupt.jacobian(Q)
    assert 2e7 * 6 * bupt.n * 8 > budget
    poses = np.zeros((2 * 10**7, 4, 4))
    with pytest.raises(fs.InputError, match="poses: 20000000 poses needs .* above the memory budget"):
        fs._core.ik_locked_batch(bupt, 2, 0.5, poses)


def test_wrong_argument_types_are_input_errors(bupt):
    T = bupt.fk(np.full(bupt.n, 0.3))
    with pytest.raises(fs.InputError, match="locked_angle: expected a number, got str 'abc'"):
        fs._core.ik_locked(bupt, 2, "abc", T)
    with pytest.raises(fs.InputError, match=r"sweep_samples: 1000000000000 is outside \[8, 100000\]"):
        fs._core.ik_locked(bupt, 2, 0.3, T, sweep_samples=10**12)
    with pytest.raises(fs.InputError, match=r"sweep_samples: expected an integer, got float"):
        fs._core.ik_locked(bupt, 2, 0.3, T, sweep_samples=12.5)
    with pytest.raises(fs.InputError, match="locked_angle"):
        fs._core.LockedIk(bupt, 2, "abc")
    # The numbers still go through: numpy scalars and ints for floats, numpy ints for ints.
    a = fs._core.ik_locked(bupt, 2, np.float64(0.3), T, sweep_samples=np.int64(120))
    b = fs._core.ik_locked(bupt, 2, 0.3, T)
    np.testing.assert_array_equal(a, b)
    assert len(b) >= 1 and np.allclose(bupt.fk(b), T, atol=1e-9)
    with pytest.raises(fs.InputError, match="target: expected a number"):
        fs.adjust(bupt, 2, np.full(bupt.n, 0.3), "x")


def test_messages_show_huge_numbers_briefly_and_name_the_argument(bupt, tmp_path):
    q = np.full(bupt.n, 0.3)
    with pytest.raises(fs.InputError) as e:
        fs.adjust(bupt, 2, q, 1e308)
    assert "inf" not in str(e.value) and "1e+308 rad" in str(e.value) and "target" in str(e.value), str(e.value)
    with pytest.raises(fs.InputError) as e:
        fs.adjust(bupt, 2, q, 0.3, dq=np.full(bupt.n, 1e308))
    assert str(e.value).startswith("dq:") and "profile" not in str(e.value), str(e.value)
    urdf = tmp_path / "r.urdf"
    urdf.write_text('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
                    '<parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
                    '<limit lower="1e308" upper="0" effort="1" velocity="1"/></joint></robot>')
    with pytest.raises(fs.InputError, match=r"lower \(1e\+308\) must be below upper \(0\)") as e:
        fs.Robot.from_file(str(urdf))
    assert "0" * 20 not in str(e.value)


def test_adjustment_options_check_each_field_by_name(bupt):
    """AdjustmentOptions (fs.adjust's only options) refuses a bad value as it is set, naming the
    field; the passive stage's fields are checked by the core when adjust runs, before any
    simulation; anything else given as options is refused by type."""
    bad = {"band_samples": 1, "max_ee_excursion": -1.0, "gravity": [1.0, 2.0], "limits": {"max_speed": 1.0},
           "active": 3, "nope": 1}
    for field, value in bad.items():
        with pytest.raises(fs.InputError, match=rf"\b{field}\b"):
            fs.AdjustmentOptions(**{field: value})
    o = fs.AdjustmentOptions(active=["J3", "J5"], limits={"max_velocity_deg_s": 2.0}, max_ee_excursion=0.5)
    assert o.active == "[J3, J5]" and o.max_ee_excursion == 0.5
    assert o.limits["max_velocity_deg_s"] == pytest.approx([2.0], rel=1e-15)
    q = np.full(bupt.n, 0.3)
    o.passive.dt = 0.5  # nested options are set in place
    with pytest.raises(fs.InputError, match=r"^dt: must be in \(0, 0.1\] s"):
        fs.adjust(bupt, 2, q, 0.3, o)
    with pytest.raises(fs.InputError, match="options: expected an AdjustmentOptions, got PassiveOptions"):
        fs.adjust(bupt, 2, q, 0.3, fs.PassiveOptions())
    with pytest.raises(fs.InputError, match=r"limits.max_velocity_deg_s: expected one value \(all joints\) or 7 \(J1..J7\), got 2"):
        fs.adjust(bupt, 2, q, 0.3, fs.AdjustmentOptions(limits={"max_velocity_deg_s": [1.0, 2.0]}))
