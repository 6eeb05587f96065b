skein_tests(solver LABEL unit LIBS skein::solver_bonmin)
