# hostile case: bad YAML syntax (an unclosed flow list)
name: [unclosed
duration_s: 2
