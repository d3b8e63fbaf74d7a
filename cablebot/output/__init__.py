"""Writing results: CSV tables, JSON documents, and the files and folders that hold them."""

from .documents import SCHEMA_VERSION, document, json_text
from .files import STDOUT, file_target, name_fits, open_output, stdout_option, write_text
from .folders import folder_target, output_folder
from .tables import (
    TIP_COLUMNS,
    SweepRows,
    SweepTables,
    csv_text,
    number_text,
    profile_columns,
    profile_csv,
    profiles_columns,
    profiles_csv,
    tension_column,
    tension_columns,
    tip_csv,
)

__all__ = [
    "SCHEMA_VERSION",
    "STDOUT",
    "TIP_COLUMNS",
    "SweepRows",
    "SweepTables",
    "csv_text",
    "document",
    "file_target",
    "folder_target",
    "json_text",
    "name_fits",
    "number_text",
    "open_output",
    "output_folder",
    "stdout_option",
    "profile_columns",
    "profile_csv",
    "profiles_columns",
    "profiles_csv",
    "tension_column",
    "tension_columns",
    "tip_csv",
    "write_text",
]
