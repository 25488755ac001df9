// placeholder: written in the scene issue
