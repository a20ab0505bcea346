"""drill_twin/physics/ancf_generated.py is what drill_twin/physics/ancf_codegen.py derives with SymPy today
(regenerated and compared text for text: a hand edit or a changed derivation fails here)."""
import pytest


@pytest.mark.slow
def test_generated_ancf_kernels_match_the_sympy_derivation():
    from drill_twin.physics import ancf_codegen

    assert ancf_codegen.TARGET.read_text() == ancf_codegen.generate(), (
        "regenerate with: python -m drill_twin.physics.ancf_codegen")
