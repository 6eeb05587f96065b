# hostile case: a tab used for indentation
name: tiny
controller:
	horizon: 3
