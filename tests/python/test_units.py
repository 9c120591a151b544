"""The reports of the Python calls name their lengths' unit in the keys, as the command's do:
units="m" (the default) or "ft" (README, "Reports"); coordinates are never converted."""

import pytest

import lode


def test_check_and_update_keys_carry_the_unit(lens):
    mesh = lode.read_mesh(lens / "lens.ply")
    metres = lode.check(mesh)
    feet = lode.check(mesh, units="ft")
    assert "volume_m3" in metres and "area_m2" in metres and "bbox_m" in metres
    assert feet["volume_ft3"] == metres["volume_m3"] and feet["area_ft2"] == metres["area_m2"]
    assert not any(k.endswith(("_m", "_m2", "_m3")) for k in feet)
    _, report = lode.update(mesh, lode.read_polylines(lens / "lines.csv"), units="ft")
    assert "max_displacement_ft" in report and "volume_after_ft3" in report
    assert "max_gap_ft" in report["crossings_merged"]


def test_a_unit_lode_does_not_know_is_refused(lens):
    with pytest.raises(lode.InvalidInput, match="units"):
        lode.check(lode.read_mesh(lens / "lens.ply"), units="yd")
