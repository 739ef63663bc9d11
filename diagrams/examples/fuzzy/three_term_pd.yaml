# A minimal inline rule base in the plcrt tree schema (blocks/include/plcrt/blocks/fuzzy/fis_io.hpp):
# a 3x3 fuzzy PD law written as a table. Use it inline as the 'fis' parameter of fuzzy.system, or
# evaluate it directly: plcrt fuzzy eval diagrams/examples/fuzzy/three_term_pd.yaml --input in.csv
name: three_term_pd
type: mamdani
and: min
implication: min
aggregation: max
defuzz: centroid
inputs:
  e:  {range: [-1, 1], terms: {N: [trimf, -2, -1, 0], Z: [trimf, -1, 0, 1], P: [trimf, 0, 1, 2]}}
  de: {range: [-1, 1], terms: {N: [trimf, -2, -1, 0], Z: [trimf, -1, 0, 1], P: [trimf, 0, 1, 2]}}
outputs:
  u:  {range: [-1, 1], terms: {N: [trimf, -2, -1, 0], Z: [trimf, -1, 0, 1], P: [trimf, 0, 1, 2]}}
table:
  rows: e
  cols: de
  output: u
  cells:
    - [P, P, Z]
    - [P, Z, N]
    - [Z, N, N]
