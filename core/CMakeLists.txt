# What every folder shares: the error types (input_error.h: InputError, bad input, and
# InvalidValue), the stop token (stop.h), and the reader of a run folder's CSV files
# (csv_reader.h: the viewer's and the exporter's).
skein_library(core)
