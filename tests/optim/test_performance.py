"""Each optimizer reaches its documented tolerance within its documented budget.

Functions (minimum 0): sphere and Rastrigin on [-5.12, 5.12]^d, Rosenbrock on [-2.048, 2.048]^d,
d = 5 and 10. Budget: ``pop_size = 50`` and ``max_iter`` as listed (iteration 0, the initial
population, comes on top). Each case runs seeds 0-4 and requires

* the median of the 5 final costs <= "tol median", and
* every one of the 5 final costs <= "tol all".

The tolerances were set from 20 seeds (0-19) measured with this implementation: "tol all" is
1.25 x the worst of 20 seeds (rounded up to two digits), "tol median" 1.5 x the larger of the
20-seed and 5-seed medians; for results below 1e-3 both are two decades above the measured
value instead (those errors spread over decades). They reflect real performance, not a
wish: WCA, PSO, DE and CMA-ES do not solve 10-D Rastrigin at this budget, Rosenbrock's
valley is slow for all but CMA-ES in 5-D, and GA's lattice-like adaptive mutation happens to
suit Rastrigin (its minima sit on the integer lattice that MATLAB's mesh steps follow). A
regression of a few-fold on the median fails the test.

    =========  ==========  ==  ========  ==========  =========  ===========  ==========
    algorithm  function    d   max_iter  median(20)  max(20)    tol median   tol all
    =========  ==========  ==  ========  ==========  =========  ===========  ==========
    wca        rastrigin    5       100           3        9.9          4.5          13
    wca        rastrigin   10       200          17         41           27          51
    wca        rosenbrock   5       100         1.7          4          2.6           5
    wca        rosenbrock  10       200         6.7        9.5           11          12
    wca        sphere       5       100     7.1e-18    1.9e-11        1e-15       1e-08
    wca        sphere      10       200     2.1e-12    7.3e-10        1e-09       1e-07
    ga         rastrigin    5       100     1.3e-05          4         0.01           5
    ga         rastrigin   10       200       5e-06          7        0.001         8.8
    ga         rosenbrock   5       100         1.7        3.9          2.7           5
    ga         rosenbrock  10       200         6.9        9.4           11          12
    ga         sphere       5       100     6.7e-09    5.8e-07        1e-06      0.0001
    ga         sphere      10       200     4.5e-08    9.7e-07        1e-05      0.0001
    pso        rastrigin    5       100           1        3.6            3         4.5
    pso        rastrigin   10       200         8.5         28           13          35
    pso        rosenbrock   5       100        0.78        1.4          1.2         1.7
    pso        rosenbrock  10       200           5        5.6            7           7
    pso        sphere       5       100     1.9e-14    2.8e-12        1e-11       1e-09
    pso        sphere      10       200     1.9e-15    8.7e-14        1e-12       1e-11
    de         rastrigin    5       100         6.2         12          9.4          15
    de         rastrigin   10       200          34         41           52          52
    de         rosenbrock   5       100         0.2       0.99          0.4         1.3
    de         rosenbrock  10       200           5        6.1          7.7         7.7
    de         sphere       5       100     9.3e-09      7e-08        1e-06       1e-05
    de         sphere      10       200     4.1e-08    1.7e-07        1e-05      0.0001
    cmaes      rastrigin    5       100        0.99          3          1.5         3.8
    cmaes      rastrigin   10       100          12         38           31          49
    cmaes      rosenbrock   5       100     1.6e-09    2.6e-07        1e-06      0.0001
    cmaes      rosenbrock  10       100         4.4        6.2          7.4         7.7
    cmaes      sphere       5       100     6.5e-20    2.1e-18        1e-17       1e-15
    cmaes      sphere      10       100     1.9e-07    7.5e-07       0.0001      0.0001
    =========  ==========  ==  ========  ==========  =========  ===========  ==========
"""

from __future__ import annotations

import numpy as np
import pytest
from _optim_functions import FUNCTIONS

from lfckit.optim import minimize

# (algorithm, function, d, max_iter, tol median, tol all); measured over 20 seeds
PERF = [
    ("wca", "rastrigin", 5, 100, 4.5, 13),  # median20 3, max20 9.9
    ("wca", "rastrigin", 10, 200, 27, 51),  # median20 17, max20 41
    ("wca", "rosenbrock", 5, 100, 2.6, 5),  # median20 1.7, max20 4
    ("wca", "rosenbrock", 10, 200, 11, 12),  # median20 6.7, max20 9.5
    ("wca", "sphere", 5, 100, 1e-15, 1e-08),  # median20 7.1e-18, max20 1.9e-11
    ("wca", "sphere", 10, 200, 1e-09, 1e-07),  # median20 2.1e-12, max20 7.3e-10
    ("ga", "rastrigin", 5, 100, 0.01, 5),  # median20 1.3e-05, max20 4
    ("ga", "rastrigin", 10, 200, 0.001, 8.8),  # median20 5e-06, max20 7
    ("ga", "rosenbrock", 5, 100, 2.7, 5),  # median20 1.7, max20 3.9
    ("ga", "rosenbrock", 10, 200, 11, 12),  # median20 6.9, max20 9.4
    ("ga", "sphere", 5, 100, 1e-06, 0.0001),  # median20 6.7e-09, max20 5.8e-07
    ("ga", "sphere", 10, 200, 1e-05, 0.0001),  # median20 4.5e-08, max20 9.7e-07
    ("pso", "rastrigin", 5, 100, 3, 4.5),  # median20 1, max20 3.6
    ("pso", "rastrigin", 10, 200, 13, 35),  # median20 8.5, max20 28
    ("pso", "rosenbrock", 5, 100, 1.2, 1.7),  # median20 0.78, max20 1.4
    ("pso", "rosenbrock", 10, 200, 7, 7),  # median20 5, max20 5.6
    ("pso", "sphere", 5, 100, 1e-11, 1e-09),  # median20 1.9e-14, max20 2.8e-12
    ("pso", "sphere", 10, 200, 1e-12, 1e-11),  # median20 1.9e-15, max20 8.7e-14
    ("de", "rastrigin", 5, 100, 9.4, 15),  # median20 6.2, max20 12
    ("de", "rastrigin", 10, 200, 52, 52),  # median20 34, max20 41
    ("de", "rosenbrock", 5, 100, 0.4, 1.3),  # median20 0.2, max20 0.99
    ("de", "rosenbrock", 10, 200, 7.7, 7.7),  # median20 5, max20 6.1
    ("de", "sphere", 5, 100, 1e-06, 1e-05),  # median20 9.3e-09, max20 7e-08
    ("de", "sphere", 10, 200, 1e-05, 0.0001),  # median20 4.1e-08, max20 1.7e-07
    ("cmaes", "rastrigin", 5, 100, 1.5, 3.8),  # median20 0.99, max20 3
    ("cmaes", "rastrigin", 10, 100, 31, 49),  # median20 12, max20 38
    ("cmaes", "rosenbrock", 5, 100, 1e-06, 0.0001),  # median20 1.6e-09, max20 2.6e-07
    ("cmaes", "rosenbrock", 10, 100, 7.4, 7.7),  # median20 4.4, max20 6.2
    ("cmaes", "sphere", 5, 100, 1e-17, 1e-15),  # median20 6.5e-20, max20 2.1e-18
    ("cmaes", "sphere", 10, 100, 0.0001, 0.0001),  # median20 1.9e-07, max20 7.5e-07
]

SEEDS = range(5)


@pytest.mark.parametrize(
    ("algorithm", "function", "d", "max_iter", "tol_median", "tol_all"),
    PERF,
    ids=[f"{p[0]}-{p[1]}-{p[2]}d" for p in PERF],
)
def test_reaches_documented_tolerance(algorithm, function, d, max_iter, tol_median, tol_all):
    fn, b = FUNCTIONS[function]
    finals = np.array(
        [
            minimize(fn, [-b] * d, [b] * d, algorithm, pop_size=50, max_iter=max_iter, rng=s).fun
            for s in SEEDS
        ]
    )
    assert np.median(finals) <= tol_median, finals
    assert finals.max() <= tol_all, finals


def test_table_covers_every_algorithm_function_and_dimension():
    cases = {(p[0], p[1], p[2]) for p in PERF}
    assert len(cases) == len(PERF) == 5 * 3 * 2
