uint32 id
Joint[15] joints
