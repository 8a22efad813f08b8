// The nearest entry of a classification table for a value (include/volren/core/table_index.h, TableIndex): the
// three numbers the table computed once, uploaded as a vec3 (minimum, scale, last entry), applied as the CPU applies
// them. Compiled ahead of every shader that reads a table.
int table_entry(float value, vec3 index) { return int(clamp((value - index.x) * index.y + 0.5, 0.0, index.z)); }
