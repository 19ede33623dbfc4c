# SPDX-License-Identifier: MIT
import os
import pathlib

import pytest

SOURCE = pathlib.Path(os.environ.get("SIGNTS_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture
def samples():
    return SOURCE / "samples"


@pytest.fixture
def clip():
    import signts

    return signts.generate(seconds=2.0, seed=3)
