"""The gaits the energetics tests share: the pronk and a bound of one shape."""

import pytest

import quadbound as qb

SHAPE = qb.Shape(r=20, p=0.6, j=1.0)


@pytest.fixture(scope="module", params=[0.0, 1.0], ids=["pronk", "bound"])
def gait(request):
    fp = qb.find_gait(SHAPE, 1.2, 1.5, request.param, stability=False)
    assert fp.ok
    return fp
