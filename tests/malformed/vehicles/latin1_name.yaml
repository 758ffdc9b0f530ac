# expect: is not valid UTF-8   (used by ../encoding_latin1_vehicle_file.yaml)
name: café
mass: 3.0
