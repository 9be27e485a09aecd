"""The research tools of `frogswim`, on the public face only: the paper's sweeps
(`sweeps`); its printed results (`published`), the model's value of each (`predictions`,
many parameter vectors a call through `batch`) and their verdicts (`validation`,
rendered by `validation_report`); calibration (`calibration_spec`, `calibration`,
`solvers`, chosen by `crossval`, its limits in `calibration_limits`, rendered by
`calibration_report`); the reproduction report (`reproduce`, rendered by
`reproduce_report`); the live
frogs (`frogs`) and which objective they optimise (`biology`, and by inverse optimal
control `ioc`, `ioc_study`; rendered by `biology_report`, `ioc_report`, `biology_figures`),
local sensitivities and gradient optima on the torch twin (`sensitivity`, `optimize`), and
the figures (`figures`).
Each module is imported on its own; this package imports none of them."""
