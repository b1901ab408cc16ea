!Fsa
name: 'main'
props:
  'a': 1
  'b': 2
multi: false
init:
  'T0_init': 1
final: !!set
  'accept_all': null
graph:
  nodes:
    'T0_S1': {}
    'T0_init': {}
    'accept_all': {}
  edges:
  - - 'T0_init'
    - 'T0_init'
    - weight: 0
      input: !!set
        0: null
        2: null
      guard: '(!a)'
      label: '(!a)'
  - - 'T0_init'
    - 'T0_S1'
    - weight: 0
      input: !!set
        1: null
        3: null
      guard: '(a)'
      label: '(a)'
  - - 'T0_S1'
    - 'T0_S1'
    - weight: 0
      input: !!set
        0: null
        1: null
      guard: '(!b)'
      label: '(!b)'
  - - 'T0_S1'
    - 'accept_all'
    - weight: 0
      input: !!set
        2: null
        3: null
      guard: '(b)'
      label: '(b)'
  - - 'accept_all'
    - 'accept_all'
    - weight: 0
      input: !!set
        0: null
        1: null
        2: null
        3: null
      guard: '(1)'
      label: '(1)'
tlc_atoms:
  'a': 'a'
  'b': 'b'
