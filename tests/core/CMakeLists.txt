skein_tests(core LABEL unit)
