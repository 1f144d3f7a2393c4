"""The facts and rules the Python package asks of the Rust side (granclust-cell and the CLI's own
functions), so that they cannot drift from the binary's."""

import numpy as np
import pytest

import granclust


def test_the_cell_comes_from_the_rust_side():
    import inspect

    cell = tuple(granclust._granclust.CELL_MM)
    assert len(cell) == 3 and all(c > 0 for c in cell)
    assert inspect.signature(granclust.criteria).parameters["cell_mm"].default == cell
    assert tuple(granclust._granclust.AXIS_NAMES) == ("n_particles", "amplitude_mm", "phase_shift_pi")


def test_criteria_refuse_an_amplitude_by_the_engines_rule():
    with pytest.raises(ValueError, match="largest amplitude allowed at θ/π = 1 is 15.000 mm"):
        granclust.criteria(np.zeros((1, 1, 3)), np.zeros(1), 16, 1)


def test_load_models_uses_the_bundle_compiled_in():
    models = granclust.load_models()
    assert models.path == "(built in: data/models)"
    assert "ks_p_cluster" in models.predict(3000, 4, 1)


def test_simulate_takes_the_physics_table():
    run = granclust.simulate(60, 2, 1, periods=2, transient=1, frames_per_period=12,
                             physics={"material": {"shear_modulus": 1.923e6}})
    assert run["config"]["material"]["shear_modulus"] == 1.923e6
    with pytest.raises(ValueError, match="unknown field `shear`"):
        granclust.simulate(60, 2, 1, periods=2, transient=1, physics={"material": {"shear": 1}})
