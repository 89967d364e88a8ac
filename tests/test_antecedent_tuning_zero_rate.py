"""sf.antecedent_tuning's rate gamma (6.117) may be 0: the law is kept and the antecedents stay
where they start (a frozen design); a negative rate is refused."""

from __future__ import annotations

import pytest
from test_fel_it2 import _tuning

from smfc_fmi import DescriptionError
from smfc_fmi.reference import ReferenceController

pytestmark = pytest.mark.unit


def test_a_zero_rate_keeps_the_antecedents_where_they_start() -> None:
    ref = ReferenceController(_tuning(0.0).lower())
    for x, s in ((0.3, 0.5), (-0.7, -0.2), (0.1, 0.9)):
        y, m1, sg0 = ref.step([x, s])[0]
        assert (m1, sg0) == (0.0, 0.4)
    moving = ReferenceController(_tuning(2.0).lower())
    for _ in range(3):
        moving.step([0.3, 0.5])
    assert moving.step([0.3, 0.5])[0][1:] != (0.0, 0.4)


def test_a_negative_rate_is_refused() -> None:
    with pytest.raises(DescriptionError) as err:
        _tuning(-1e-9)
    assert (err.value.field, err.value.value) == ("antecedent_tuning.gamma", -1e-9)
