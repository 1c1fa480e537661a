name: x
include: /dev/zero
