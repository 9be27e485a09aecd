"""The compiled, batched power stroke (docs/numerics.md): numba builds of the physics
(`builds`), the forces at one instant (`dynamics`), the RK4 integrator over batches of
strokes (`integrator`), extrema located between samples (`peaks`), the joint work (`work`),
the names of each stroke's outputs (`fields`) and how they are written (`outputs`), and
solve_ivp's reference stroke that checks them (`reference`). Imports only compile and
physics; `frog_env.model` is its public face."""
