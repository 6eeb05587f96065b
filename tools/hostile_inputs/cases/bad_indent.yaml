# hostile case: bad YAML syntax (inconsistent indentation)
name: tiny
vehicles:
  - name: leader
     position_m: [0, 0]
