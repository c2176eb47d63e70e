uint64 requester_id
uint64 seq
int64 t1_ns
int64 t2_ns
int64 t3_ns
uint64 responder_id
uint32 streams
