# expect: -: <spec>: the spec is empty; expected a mapping with name, plant, reference and controller
# nothing here
