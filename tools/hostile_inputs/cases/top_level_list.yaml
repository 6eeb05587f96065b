# hostile case: the top level is a list
- name: tiny
- duration_s: 2
