"""The equations of docs/model.md as plain elementwise numpy functions, each named for its
quantity: the prescribed foot motion (§2, `kinematics`), the water's forces on the feet, the
leg segments and the body (§3-4, `hydrodynamics`), and the leg's inverse dynamics (§5,
`leg`). Scalars or broadcasting arrays in, arithmetic and ufuncs only, so that
`frog_env.kernel` compiles the very same functions with numba. Imports only physics."""
