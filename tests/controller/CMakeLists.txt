skein_tests(controller LABEL unit LIBS skein::solver_bonmin)
