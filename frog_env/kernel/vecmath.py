"""A cosine the compiled kernel's loop over strokes can vectorize.

numba has no vector libm here (no SVML): a call to np.cos keeps the loop scalar. This
arithmetic-only version (Cody-Waite reduction, Cephes' minimax polynomials) is within a few
ulp of libm (tests/test_physics.py).
"""

import numpy as np

from ..compile.jit import njit


@njit(inline="always")
def cos(x):
    """cos(x) to a few ulp (checked for |x| <= 4 pi; the foot angle stays far inside)."""
    quadrant = np.rint(x * (2.0 / np.pi))
    y = (
        x
        - quadrant * 1.5707963267341256
        - quadrant * 6.077100506506192e-11
        - quadrant * 2.0222662487959506e-21
    )
    z = y * y
    cos_y = (
        1.0
        - 0.5 * z
        + z
        * z
        * (
            4.16666666666665929218e-2
            + z
            * (
                -1.38888888888730564116e-3
                + z
                * (
                    2.48015872987670414957e-5
                    + z
                    * (
                        -2.75573172723441909470e-7
                        + z * (2.08761463822329611076e-9 + z * -1.13826398067944859590e-11)
                    )
                )
            )
        )
    )
    sin_y = y + y * z * (
        -1.66666666666666307295e-1
        + z
        * (
            8.33333333332211858878e-3
            + z
            * (
                -1.98412698295895385996e-4
                + z
                * (
                    2.75573136213857245213e-6
                    + z * (-2.50507477628578072866e-8 + z * 1.58962301576546568060e-10)
                )
            )
        )
    )
    q = quadrant - 4.0 * np.floor(quadrant * 0.25)  # quadrant mod 4, as a float
    value = sin_y if q == 1.0 or q == 3.0 else cos_y
    return -value if q == 1.0 or q == 2.0 else value
