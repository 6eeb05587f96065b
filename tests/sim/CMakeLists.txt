skein_tests(sim LABEL unit)
