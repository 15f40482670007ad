sensors: !!binary aGVsbG8=
