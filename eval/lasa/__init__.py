"""The LASA handwriting set (Khansari-Zadeh & Billard 2011) on the slider: human demonstrations."""
