skein_tests(geometry LABEL unit)
