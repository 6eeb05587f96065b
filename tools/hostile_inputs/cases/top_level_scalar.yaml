# hostile case: the top level is a scalar
just some text
