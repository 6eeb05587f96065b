skein_tests(render LABEL render)
