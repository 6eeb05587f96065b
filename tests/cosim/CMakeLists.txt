skein_tests(cosim LABEL integration)
