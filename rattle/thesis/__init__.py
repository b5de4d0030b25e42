"""The reproduction of Zhao (2002): chapter studies, chapter figures, the ledger and the report helper.

The core package never imports this layer; the notebooks and the book build use it.
"""
