int64 stamp_ns
uint64 seq
uint32 flags
uint32 count
Person[4] persons
