# Numbered examples, one folder and one main.cpp each, sharing examples/common.
