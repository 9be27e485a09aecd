"""The research tools of `frogswim`, on the public face only: the paper's sweeps
(`sweeps`), calibration (`calibration`), the reproduction report (`reproduce`), the live
frogs (`frogs`) and which objective they optimise (`biology`, and by inverse optimal
control `ioc`, `ioc_study`; rendered by `biology_report`, `ioc_report`, `biology_figures`),
local sensitivities and gradient optima on the torch twin (`sensitivity`, `optimize`), and
the figures (`figures`).
Each module is imported on its own; this package imports none of them."""
