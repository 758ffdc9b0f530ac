# expect: the file is empty
# at: empty_file.yaml:1:1
