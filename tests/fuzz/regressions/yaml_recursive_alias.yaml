name: x
body: &a [*a]
