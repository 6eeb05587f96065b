skein_tests(controller LABEL unit LIBS skein::controller_bonmin)
