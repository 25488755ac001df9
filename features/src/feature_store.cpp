// placeholder: features issue
