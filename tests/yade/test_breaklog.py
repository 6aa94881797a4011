"""breaks.csv writer and crack-jump directions (pure numpy)."""
import numpy as np

from icefloe import breaklog
from icefrac_acoustics.events import COLUMNS, DIRECTION_COLUMNS, read_breaks


def test_columns_are_the_contract(tmp_path):
    path = tmp_path / "breaks.csv"
    log = breaklog.BreakLog(str(path))
    assert path.read_text().splitlines() == [
        "t_s,iter,id1,id2,x_m,y_m,length_m,nx,ny,opening_m,energy_j,tx,ty"]
    log.write(0.5, 12, np.array([[3, 4]]), np.array([[11.0, 15.2]]), np.array([1.1]),
              np.array([[0.0, 1.0]]), np.array([1e-4]), np.array([20.0]), (10.0, 15.0))
    # flushed in the call, before close
    rows = path.read_text().splitlines()
    assert len(rows) == 2
    log.close()
    data = read_breaks(path)
    assert data["iter"][0] == 12 and data["id2"][0] == 4
    assert data["tx"][0] == 1.0 and data["ty"][0] == 0.0


def test_jump_direction_points_away_from_the_tip():
    rng = np.random.default_rng(0)
    tip = np.array([10.0, 15.0])
    mid = rng.uniform(0, 30, (200, 2))
    ang = rng.uniform(0, 2 * np.pi, 200)
    n = np.column_stack([np.cos(ang), np.sin(ang)])
    t = breaklog.jump_direction(mid, n, tip)
    assert np.allclose(np.linalg.norm(t, axis=1), 1.0)
    assert np.allclose(np.einsum("ij,ij->i", t, n), 0.0)
    ahead = mid[:, 0] >= tip[0]
    assert np.all(np.einsum("ij,ij->i", mid[ahead] - tip, t[ahead]) >= 0)
    assert np.all(t[~ahead, 0] >= 0)


def test_empty_log_reads_as_empty_arrays(tmp_path):
    path = tmp_path / "breaks.csv"
    breaklog.BreakLog(str(path)).close()
    data = read_breaks(path)
    assert set(data) == set(COLUMNS + DIRECTION_COLUMNS) and all(len(v) == 0 for v in data.values())
