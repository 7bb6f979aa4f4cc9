"""Sphinx hook: equations are numbered per page, and a lab's read ``(lab.n)``: (2.3) in Lab 02.

Sphinx numbers labelled display equations per document (``node["number"]`` = 1, 2, ...) unless
``numfig`` and ``math_numfig`` are both on, which jupyter-book's ``numfig: true`` makes a
numbering running across the whole book. ``_config.yml`` therefore sets
``math_numfig: false``, and this hook prefixes the lab number on the pages ``labs/NN_*``, in
the equation itself and in the math domain (so ``{eq}`` references read the same). These are
the numbers the student notebooks get (``ndclab.course.myst.equation_numbers``) and that the
exercises cite ("Eq. (2.2)").
"""

import re

from docutils import nodes

_LAB = re.compile(r"(?:^|/)labs/(\d\d)_[^/]*$")


def _number_lab_equations(app, doctree):
    docname = app.env.docname
    m = _LAB.search(docname)
    if not m:
        return
    lab = int(m.group(1))
    equations = app.env.get_domain("math").equations
    for node in doctree.findall(nodes.math_block):
        label, number = node.get("label"), node.get("number")
        if label and isinstance(number, int):
            node["number"] = f"{lab}.{number}"
            equations[label] = (docname, node["number"])


def _check_config(app, config):
    if config.math_numfig and config.numfig:
        raise ValueError("lab_equations needs math_numfig: false (numfig numbers run across "
                         "the whole book)")


def setup(app):
    app.connect("config-inited", _check_config)
    app.connect("doctree-read", _number_lab_equations)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
