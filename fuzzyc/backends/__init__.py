"""Backends: IR -> {filename: text}, through the jinja2 templates in templates/.

A backend reads only the IR (never the AST or the model) and writes nothing
itself: the CLI decides where and how the files are written.
"""
