// placeholder: renderer issue
