uint64 requester_id
uint64 seq
int64 t1_ns
