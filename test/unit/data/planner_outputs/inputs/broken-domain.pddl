(define (domain
