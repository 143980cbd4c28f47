"""The jinja2 templates of the generated C: package data of hevo (installed as hevo.templates)."""
