"""The closed loop as an FMI system: the SSP archive of the turn (`ssp`), its masters (the
harness's Gauss-Seidel/Jacobi, libcosim, fmpy), the slave wrapper and the comparison."""
