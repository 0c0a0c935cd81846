"""The map's .vti (written without vtk) read back by VTK itself (pip vtk: vtkXMLImageDataReader)
holds the same IKPI array, grid and layers as the .npz."""
import numpy as np
import pytest

import freeswing as fs
from freeswing.voxelmap import VoxelMap

# A test dependency (pyproject test extra, tools/setup.sh): imported, never skipped, so that a
# CI machine without it fails here instead of passing without the check.
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def read_vti(path):
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(str(path))
    r.Update()
    img = r.GetOutput()
    dims = np.array(img.GetDimensions()) - 1  # points → cells
    cd = img.GetCellData()
    layers = {cd.GetArrayName(i): vtk_to_numpy(cd.GetArray(i)).reshape(tuple(dims), order="F")
              for i in range(cd.GetNumberOfArrays())}
    return np.array(img.GetOrigin()), np.array(img.GetSpacing()), tuple(dims), layers


@pytest.mark.parametrize("mode", ["monte-carlo", "fixed-attitude"])
def test_vtk_reads_the_same_ikpi_as_the_npz(tmp_path, mode):
    bupt = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    q = np.radians([115.6, 76.0, 45.6, 105.4, -76.4, -82.1, -176.1])
    m = fs.build_map(bupt, 2, q[1], q, mode=mode, cell=2.0, samples=3000, seed=4, progress=False)
    m.save(tmp_path / "map.npz")
    m.save(tmp_path / "map.vti")
    npz = VoxelMap.load(tmp_path / "map.npz")
    origin, spacing, shape, layers = read_vti(tmp_path / "map.vti")
    assert shape == npz.ikpi.shape
    np.testing.assert_array_equal(origin, npz.origin)
    np.testing.assert_array_equal(spacing, [npz.cell] * 3)
    u = layers["ikpi"]
    assert u.dtype == np.float32 and np.isfinite(u).sum() > 0 and np.isnan(u).sum() > 0
    np.testing.assert_array_equal(u, npz.ikpi)  # NaN where unreachable, in the same cells
    for name, arr in npz.layers.items():
        np.testing.assert_array_equal(layers[name], arr, err_msg=name)
